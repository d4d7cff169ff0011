from biped.model import codegen


def test_generated_source_is_up_to_date():
    """Regenerating from biped.model.equations changes nothing (run `make generate` after editing it), and
    generated/ holds nothing else (``make generate`` removes a module it no longer writes)."""
    texts = codegen.generate()
    for name, text in texts.items():
        assert (codegen.GENERATED / name).read_text() == text, f"biped/model/generated/{name} is stale"
    assert sorted(p.name for p in codegen.GENERATED.glob("*.py")) == sorted(texts)


def test_scalar_and_batched_share_one_body():
    """Each system is printed once: its scalar and batched modules differ only in their header, and the
    index modules scalar.py and batched.py name every system."""
    texts = codegen.generate()
    for name in codegen.SYSTEMS:
        scalar = texts[f"scalar_{name}.py"].split("import cos, sin", 1)[1]
        batched = texts[f"batched_{name}.py"].split("import cos, sin", 1)[1]
        assert scalar == batched and f"\ndef {name}(" in scalar, name
    from biped.model.generated import batched, scalar

    for name in codegen.SYSTEMS:
        assert getattr(scalar, name).__module__ == f"biped.model.generated.scalar_{name}"
        assert getattr(batched, name).__module__ == f"biped.model.generated.batched_{name}"
        assert getattr(scalar, name).__globals__["sin"].__module__ == "math"
        assert getattr(batched, name).__globals__["sin"] is __import__("numpy").sin


def test_compact_systems_are_the_scalar_ones():
    """The kernel's compact systems (reduced modulo sin^2 + cos^2 = 1, robot-only coefficients computed
    once) give the same A and b as the systems printed as SymPy derives them, at random states."""
    import math

    import numpy as np

    from biped.model.generated import compact, scalar
    from biped.model.parameters import Parameters

    rng = np.random.default_rng(7)
    for _ in range(3):  # three robots: the default and two with random lengths, masses, inertias and bodies
        c = tuple(float(v) for v in Parameters().model_constants)
        if _:
            body = (*rng.uniform(0.2, 0.8, 4), *rng.uniform(-0.05, 0.05, 4), *rng.uniform(0.0, 0.2, 3))
            c = tuple(v * rng.uniform(0.5, 2.0) for v in c[:12]) + (c[12],) + body
        k = compact.reduced_constants(c)
        for _ in range(300):
            th, w = tuple(rng.uniform(-4, 4, 3)), tuple(rng.uniform(-20, 20, 3))
            a, b = rng.uniform(-30, 30, 2)
            s, co = tuple(map(math.sin, th)), tuple(map(math.cos, th))
            pairs = ((scalar.stance_reduced(th, w, a, c), compact.stance_reduced(s, co, w, a, k)),
                     (scalar.flight_reduced(th, a, b, c), compact.flight_reduced(s, co, a, b, k)),
                     (scalar.flight_reduced_acceleration(th, w, a, b, c),
                      compact.flight_reduced_acceleration(s, co, w, a, b, k)))
            for full, short in pairs:
                full, short = np.array(full, dtype=float), np.array(short, dtype=float)
                scale = np.max(np.abs(full)) + 1.0
                np.testing.assert_allclose(short, full, rtol=0, atol=1e-12 * scale)
