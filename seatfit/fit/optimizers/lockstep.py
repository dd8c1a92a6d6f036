"""Run several sequential solvers side by side, their evaluations batched into one call.

A solver such as ``scipy.optimize.least_squares`` asks for one residual vector (or one
Jacobian's worth of perturbed points) at a time. Run from eight starts one after the
other, that is eight times as many model calls as needed: the model evaluates a batch
of parameter sets for little more than the cost of one. :func:`run` runs each solver in
a thread of its own (used as a coroutine, not for parallelism): whenever every live
solver is waiting for an evaluation, their requests are stacked, evaluated in ONE call
in the calling thread, and handed back. The order of the stack is the solvers' order,
so the same inputs give the same bits.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["run", "Stopped"]


class _Aborted(Exception):
    """Raised inside a solver's thread when the batched evaluation failed."""


class Stopped(Exception):
    """Raised inside a solver's thread by ``request`` when ``screen`` stopped it."""


class _Exchange:
    def __init__(self, n_tasks: int):
        self.cv = threading.Condition()
        self.pending: dict[int, np.ndarray] = {}
        self.answers: dict[int, Any] = {}
        self.alive = n_tasks

    def request(self, task: int, X: np.ndarray) -> np.ndarray:
        with self.cv:
            self.pending[task] = X
            self.cv.notify_all()
            while task not in self.answers:
                self.cv.wait()
            out = self.answers.pop(task)
        if isinstance(out, Stopped):
            raise out
        if isinstance(out, BaseException):
            raise _Aborted from out
        return out

    def done(self) -> None:
        with self.cv:
            self.alive -= 1
            self.cv.notify_all()


def run(tasks: Sequence[Callable[[Callable[[np.ndarray], np.ndarray]], Any]],
        evaluate: Callable[[np.ndarray], np.ndarray],
        screen: Callable[[list[int], dict[int, Any]], set[int]] | None = None) -> list[Any]:
    """Run ``task(request)`` for every task, ``request(X)`` answered by batched ``evaluate``.

    Parameters
    ----------
    tasks : callables taking ``request``; ``request(X)`` with X of shape (n_rows, n)
        returns ``evaluate`` of those rows, shape (n_rows, ...).
    evaluate : batched function, (n_rows, n) -> (n_rows, ...), called in this thread.
    screen : optional ``screen(waiting, finished) -> ids``, called in this thread before
        each batch with the ids of the waiting tasks and ``{id: result}`` of the tasks
        that have returned; the tasks it names get :class:`Stopped` raised from their
        request instead of an answer. Called at the same points whatever the threads'
        timing, so a screen that depends only on its arguments and on state the tasks
        wrote before requesting keeps the run deterministic.

    Returns
    -------
    Each task's return value, or the exception it raised, in the tasks' order. An
    exception raised by ``evaluate`` stops every task and is raised here.
    """
    exchange = _Exchange(len(tasks))
    results: list[Any] = [None] * len(tasks)

    def body(i: int, task) -> None:
        try:
            results[i] = task(lambda X: exchange.request(i, X))
        except BaseException as e:    # noqa: BLE001 - handed to the caller
            results[i] = e
        finally:
            exchange.done()

    threads = [threading.Thread(target=body, args=(i, t), daemon=True)
               for i, t in enumerate(tasks)]
    for t in threads:
        t.start()
    failure: BaseException | None = None
    with exchange.cv:
        while True:
            while exchange.alive and len(exchange.pending) < exchange.alive:
                exchange.cv.wait()
            if not exchange.alive:
                break
            order = sorted(exchange.pending)
            if screen is not None:
                finished = {i: r for i, r in enumerate(results) if r is not None}
                stop = set(screen(order, finished))
                for i in stop & set(order):
                    exchange.answers[i] = Stopped()
                    del exchange.pending[i]
                order = [i for i in order if i not in stop]
                if not order:
                    exchange.cv.notify_all()
                    continue
            blocks = [np.atleast_2d(exchange.pending[i]) for i in order]
            exchange.pending.clear()
            try:
                out = evaluate(np.vstack(blocks))
                at = np.cumsum([0] + [len(b) for b in blocks])
                for k, i in enumerate(order):
                    exchange.answers[i] = out[at[k]:at[k + 1]]
            except BaseException as e:    # noqa: BLE001 - every task stops, then re-raised
                failure = failure or e
                for i in order:
                    exchange.answers[i] = e
            exchange.cv.notify_all()
    for t in threads:
        t.join()
    if failure is not None:
        raise failure
    return results
