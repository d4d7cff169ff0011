"""Measure CasADi (+IPOPT) and opty (+cyipopt) on one common problem (issue 18's solver choice).

The problem: the stance phase in the joint angles (foot fixed flat), 3 torques, Lagrange's equations of
biped.model.equations.lagrange_system (rows 3-5, the foot's coordinates at rest), fixed duration 0.3 s,
from rest in configuration 1's shank angle with thigh/torso at 2.6/0.4 rad to a given final posture and
rates; minimise the integral of sum tau^2 / tau_max^2; torques bounded by the h1 limits. Both with
backward-Euler transcription (opty's default), N nodes, IPOPT tol 1e-8.
Run (docs/optimal.md): in a throwaway venv, not the project's (opty and cyipopt are not pinned; cyipopt
builds against Debian's coinor-libipopt-dev, liblapack-dev, libblas-dev):

    python3 -m venv /tmp/optyvenv && /tmp/optyvenv/bin/pip install casadi==3.8.2 opty==1.5.0 cyipopt==1.7.0
    /tmp/optyvenv/bin/python bench/solver_comparison.py 60

Writes /tmp/solvercmp/results_<N>.json.
"""
import sys, time, json
import numpy as np
import sympy as sp
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from biped.model import equations as eq
from biped.model.parameters import Parameters

N = int(sys.argv[1]) if len(sys.argv) > 1 else 60
T = 0.3
params = Parameters()
tau_max = np.array([80.0, 600.0, 400.0])
M, b, _ = eq.lagrange_system()
const = dict(zip(eq.CONSTANTS, params.model_constants))
foot = {eq.q[0]: 0, eq.q[1]: 0, eq.q[2]: 0, eq.qd[0]: 0, eq.qd[1]: 0, eq.qd[2]: 0}
M33 = M[3:, 3:].xreplace(foot).xreplace(const)
b3 = b[3:, 0].xreplace(foot).xreplace(const)
th0 = np.array([np.pi / 3 - 0.1, 2.6, 0.4])
th1 = np.array([1.3, 2.0, 1.2]); w1 = np.array([3.0, -2.0, 2.0])
results = {}

# --- CasADi
import casadi as ca
s = ca.SX.sym("th", 3); w = ca.SX.sym("w", 3)
fM = sp.lambdify([[eq.q[5], eq.q[8], eq.q[11]], [eq.qd[5], eq.qd[8], eq.qd[11]]], M33, modules=[{"sin": ca.sin, "cos": ca.cos, "ImmutableDenseMatrix": lambda rows: rows}])
fb = sp.lambdify([[eq.q[5], eq.q[8], eq.q[11]], [eq.qd[5], eq.qd[8], eq.qd[11]]], b3, modules=[{"sin": ca.sin, "cos": ca.cos, "ImmutableDenseMatrix": lambda rows: rows}])
t0 = time.perf_counter()
Mx = ca.vertcat(*[ca.horzcat(*[fM([s[0], s[1], s[2]], [w[0], w[1], w[2]])[i][j] for j in range(3)]) for i in range(3)])
bx = ca.vertcat(*[fb([s[0], s[1], s[2]], [w[0], w[1], w[2]])[i][0] for i in range(3)])
u = ca.SX.sym("u", 3)
Q = ca.vertcat(u[0] - u[1], u[1] - u[2], u[2])
a_ = ca.SX.sym("a", 3)
res = ca.Function("res", [s, w, a_, u], [Mx @ a_ - Q - bx])
opti = ca.Opti()
X = opti.variable(3, N); W = opti.variable(3, N); U = opti.variable(3, N)
h = T / (N - 1)
for k in range(N - 1):
    opti.subject_to(X[:, k + 1] == X[:, k] + h * W[:, k + 1])
    opti.subject_to(res(X[:, k + 1], W[:, k + 1], (W[:, k + 1] - W[:, k]) / h, U[:, k + 1]) == 0)
opti.subject_to(X[:, 0] == th0); opti.subject_to(W[:, 0] == 0)
opti.subject_to(X[:, -1] == th1); opti.subject_to(W[:, -1] == w1)
for j in range(3):
    opti.subject_to(opti.bounded(-tau_max[j], U[j, :], tau_max[j]))
opti.minimize(h * ca.sumsqr(U / ca.repmat(ca.DM(tau_max), 1, N)))
for k in range(N):
    opti.set_initial(X[:, k], th0 + (th1 - th0) * k / (N - 1))
opti.solver("ipopt", {"ipopt.tol": 1e-8, "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "expand": True})
t1 = time.perf_counter()
sol = opti.solve()
t2 = time.perf_counter()
results["casadi"] = {"version": ca.__version__, "build_s": t1 - t0, "solve_s": t2 - t1,
                     "iterations": opti.stats()["iter_count"], "objective": float(sol.value(opti.f)),
                     "status": opti.stats()["return_status"]}
print(results["casadi"], flush=True)

# --- opty
import opty
from opty import Problem
t = sp.Symbol("t")
p1, p2, p3, w1s, w2s, w3s, u1, u2, u3 = [sp.Function(n)(t) for n in ("p1", "p2", "p3", "w1", "w2", "w3", "u1", "u2", "u3")]
sub = {eq.q[5]: p1, eq.q[8]: p2, eq.q[11]: p3, eq.qd[5]: w1s, eq.qd[8]: w2s, eq.qd[11]: w3s}
Mt, bt = M33.xreplace(sub), b3.xreplace(sub)
wv = sp.Matrix([w1s, w2s, w3s])
eom = sp.Matrix([p1.diff(t) - w1s, p2.diff(t) - w2s, p3.diff(t) - w3s]).col_join(
    Mt * wv.diff(t) - (sp.Matrix([u1 - u2, u2 - u3, u3]) + bt))
t0 = time.perf_counter()
def obj(free):
    us = free[6 * N:].reshape(3, N)
    return h * float(np.sum((us / tau_max[:, None]) ** 2))
def obj_grad(free):
    g = np.zeros_like(free)
    us = free[6 * N:].reshape(3, N)
    g[6 * N:] = (2 * h * us / tau_max[:, None] ** 2).ravel()
    return g
states = (p1, p2, p3, w1s, w2s, w3s)
inst = [p1.func(0.0) - th0[0], p2.func(0.0) - th0[1], p3.func(0.0) - th0[2],
        w1s.func(0.0), w2s.func(0.0), w3s.func(0.0),
        p1.func(T) - th1[0], p2.func(T) - th1[1], p3.func(T) - th1[2],
        w1s.func(T) - w1[0], w2s.func(T) - w1[1], w3s.func(T) - w1[2]]
bounds = {u1: (-80.0, 80.0), u2: (-600.0, 600.0), u3: (-400.0, 400.0)}
prob = Problem(obj, obj_grad, eom, states, N, h, instance_constraints=inst, bounds=bounds, time_symbol=t)
prob.add_option("tol", 1e-8); prob.add_option("print_level", 0)
guess = np.zeros(prob.num_free)
for j in range(3):
    guess[j * N:(j + 1) * N] = np.linspace(th0[j], th1[j], N)
t1 = time.perf_counter()
x, info = prob.solve(guess)
t2 = time.perf_counter()
results["opty"] = {"version": opty.__version__, "build_s": t1 - t0, "solve_s": t2 - t1,
                   "status": info["status_msg"].decode() if isinstance(info["status_msg"], bytes) else str(info["status_msg"]),
                   "objective": float(info["obj_val"])}
print(results["opty"], flush=True)
__import__("os").makedirs("/tmp/solvercmp", exist_ok=True)
json.dump(results, open(f"/tmp/solvercmp/results_{N}.json", "w"), indent=1)
