"""Solver sessions of a problem: one owner for posture and motion problems.

A problem (:class:`vitruvian.posture.PostureProblem`, :class:`vitruvian.motion.MotionProblem`)
describes; a session owns what a solve leaves behind (warm starts, solver objects, buffers).
:class:`SessionOwner` gives a problem the bookkeeping both share, with one set of semantics:

- ``problem.session()`` makes a new session (the problem class says which kind); the problem
  keeps a weak reference to each, so it can tell them when its compiled code changes.
- ``problem.default_session()`` is the calling thread's own session, made on first use; the
  problem's ``solve`` uses it, so two threads solving one problem never share warm starts.
- ``problem.reset()`` forgets the warm state of the calling thread's default session only:
  the next ``solve`` in this thread starts cold, exactly as a first one, and a reset in one
  thread never changes what another thread's next solve starts from (so a parallel sweep that
  resets before each point gives the same files as a sequential one). A session made with
  ``session()`` is reset with its own ``reset()``.

A problem is pickled as its description: what ``_build`` makes from it (the CasADi graph and
functions) and the sessions are left out and rebuilt on unpickling, so a problem sent to another
process (a Dask worker) arrives with no sessions and solves like the original.
"""

from __future__ import annotations

import threading
import weakref
from typing import Any

from vitruvian import _backend

__all__ = ["SessionOwner"]


class SessionOwner:
    """Mixin for problems that hand out solver sessions (see the module docstring)."""

    #: Attributes that hold sessions or locks: left out of the pickled state.
    _SESSION_ATTRIBUTES: tuple[str, ...] = ("_local", "_sessions", "_sessions_lock")

    _built_names: frozenset[str] = frozenset()

    def _build(self) -> None:
        raise NotImplementedError

    def _build_from_description(self) -> None:
        """Run ``_build`` (under the CasADi lock) and remember which attributes it made: they
        are rebuilt, not pickled."""
        before = set(self.__dict__)
        with _backend.SYMBOLIC_LOCK:
            self._build()
        self._built_names = frozenset(set(self.__dict__) - before)

    def __getstate__(self) -> dict[str, Any]:
        """The problem's description: no built CasADi objects, no sessions."""
        return {k: v for k, v in self.__dict__.items()
                if k not in self._built_names and k not in self._SESSION_ATTRIBUTES}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._init_sessions()
        self._build_from_description()

    def _init_sessions(self) -> None:
        self._local = threading.local()
        self._sessions: weakref.WeakSet[Any] = weakref.WeakSet()
        self._sessions_lock = threading.Lock()

    def _register_session(self, session: Any) -> Any:
        """Remember a new session (weakly) and return it."""
        with self._sessions_lock:
            self._sessions.add(session)
        return session

    def _live_sessions(self) -> list[Any]:
        """Every session of this problem still alive (default and explicit ones)."""
        with self._sessions_lock:
            return list(self._sessions)

    def session(self) -> Any:
        raise NotImplementedError

    def default_session(self) -> Any:
        """The calling thread's default session (used by ``solve``), made on first use."""
        session = getattr(self._local, "session", None)
        if session is None:
            session = self.session()
            self._local.session = session
        return session

    def reset(self) -> None:
        """Forget the previous solution of the calling thread's default session (the one
        ``solve`` uses): its next solve starts cold, exactly as a first one. Other threads'
        sessions and sessions made with ``session()`` are untouched (reset those with their
        own ``reset()``)."""
        session = getattr(self._local, "session", None)
        if session is not None:
            session.reset()
