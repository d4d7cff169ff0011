"""SIGINT, SIGTERM and SIGHUP held while files are written or chunks run (:class:`SignalHold`).

:func:`biped.io.outputs.write_set` holds them while it commits a set of files, the sweep
(:mod:`biped.analysis.sweep`, :mod:`biped.cli.sweep`) while its chunks run and its file is written.
"""

from __future__ import annotations

import signal
import threading


class Interrupted(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP arrived while a :class:`SignalHold` was armed; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class SignalHold:
    """SIGINT, SIGTERM and SIGHUP inside a ``with`` block: :class:`Interrupted` while armed, held while deferred.

    :func:`write_set` arms it while it stages (a stop aborts the staging) and defers during the commit;
    :func:`biped.cli.sweep.main` arms it while the chunks run (a stop cancels them) and defers during the final
    write. The first signal raises :class:`Interrupted` and defers the rest (one stop is enough: the
    clean-up it starts is not interrupted again); a signal that comes while deferred waits in
    ``pending``, and ``requested`` keeps the first signal that came at all (for a caller whose code may
    swallow the exception). A flag, not a signal mask: a mask is per thread, and the kernel hands a
    process's signal to any thread that does not block it (NumPy's, Dask's), whose C handler still wakes
    the main thread, where Python runs the handler.

    Taken only in the main thread (Python's rule for signal handlers) and only where the signal's handler
    is the default one (``SIG_DFL``, Python's KeyboardInterrupt): an ignored signal (``nohup``) stays
    ignored, and an enclosing hold keeps the signals it took, so holds nest. On exit the old handlers come
    back and a pending signal is delivered again (``signal.raise_signal``): the old handler acts
    (KeyboardInterrupt, or the end of the process as the signal says), unless :meth:`handled` was called.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

    def __init__(self, deferred: bool = False):
        """``deferred``: start deferred (no moment between taking the signals and :meth:`defer`)."""
        self.previous = {}
        self.pending = None
        self.requested = None
        self.deferring = deferred
        self.dropping = False

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for signum in self.SIGNALS:
                handler = signal.getsignal(signum)
                if handler in (signal.SIG_DFL, signal.default_int_handler):
                    self.previous[signum] = handler
                    signal.signal(signum, self._handle)
        return self

    def _handle(self, signum, frame):
        self.requested = self.requested or signum
        if self.dropping:
            return
        if self.deferring:
            self.pending = self.pending or signum
        else:
            self.deferring = True
            self.pending = signum
            raise Interrupted(signum)

    def defer(self):
        """Signals wait in ``pending`` from now on."""
        self.deferring = True

    def arm(self):
        """Signals raise :class:`Interrupted` again; one that came while deferred raises it now."""
        self.deferring = False
        if self.pending is not None:
            self.deferring = True
            raise Interrupted(self.pending)

    def handled(self):
        """The caller has acted on the stop (its exit status says which): a pending signal is forgotten, later
        ones are dropped, and nothing is delivered again on exit."""
        self.pending, self.dropping = None, True

    def __exit__(self, kind, value, traceback):
        for signum, handler in self.previous.items():
            signal.signal(signum, handler)
        if self.pending is not None:
            signum, self.pending = self.pending, None
            signal.raise_signal(signum)  # the old handler acts now: KeyboardInterrupt, or the end
        return False  # an Interrupted that got here goes on as the KeyboardInterrupt it is
