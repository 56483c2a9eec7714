"""Running simpleFoam on a case and judging convergence on the force coefficients.

Residual-based stopping (``residualControl``) does not trigger on these cases: the residuals of a
2-D airfoil case with a wall-resolved boundary layer stall at 1e-4..1e-6 long after the forces
stop changing. So the run is watched from outside: every few seconds the total force coefficients
written by the ``coeffs_total`` function object are read and :func:`judge` decides:

* **converged** - after at least ``min_iterations``, over the last ``window`` iterations the
  spread (max - min) of CL and of CD is below ``tolerance`` times max(|mean|, floor), floors 0.05
  for CL and 0.005 for CD (so a lift near zero is judged on an absolute scale);
* **diverged** - a coefficient is NaN or infinite, or |CL| or |CD| exceeds ``blowup`` (default 50);
* **not converged** - ``max_iterations`` reached without the above.

On convergence the solver is told to write and stop (``stopAt writeNow`` in ``controlDict``, which
the running solver re-reads); on divergence it is stopped. Only a converged run is passed on as data.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tailglide.cfd import foam
from tailglide.cfd.results import bounded_iterations, read_coefficients
from tailglide.errors import AeroDataError
from tailglide.io import save_text

CONVERGED, NOT_CONVERGED, DIVERGED, FAILED = "converged", "not converged", "diverged", "failed"


@dataclass(frozen=True)
class Convergence:
    """Stopping rule on the force coefficients (see the module docstring)."""

    window: int = 100
    tolerance: float = 1e-3
    min_iterations: int = 200
    max_iterations: int = 3000
    cl_floor: float = 0.05
    cd_floor: float = 0.005
    blowup: float = 50.0

    def __post_init__(self) -> None:
        if not (2 <= self.window <= self.max_iterations and 0 < self.tolerance < 1
                and 0 <= self.min_iterations <= self.max_iterations):
            raise ValueError(f"{self}: allowed: 2 <= window <= max_iterations, 0 < tolerance < 1, "
                             "0 <= min_iterations <= max_iterations")


@dataclass(frozen=True)
class Verdict:
    state: str  # "running", CONVERGED, DIVERGED
    message: str
    iterations: int


def judge(iterations: np.ndarray, cl: np.ndarray, cd: np.ndarray, rule: Convergence) -> Verdict:
    """Decide from the histories of the total CL and CD (pure function; see module docstring)."""
    n = int(iterations[-1]) if len(iterations) else 0
    if len(cl) and (not np.all(np.isfinite(cl)) or not np.all(np.isfinite(cd))):
        return Verdict(DIVERGED, f"NaN or infinite force coefficient at iteration {n}", n)
    # the first iterations of an impulsive start may overshoot: blow-up counts after iteration 20
    wild = (np.asarray(iterations) > 20) & ((np.abs(cl) > rule.blowup) | (np.abs(cd) > rule.blowup))
    if np.any(wild):
        i = int(np.argmax(wild))
        return Verdict(DIVERGED, f"|CL| or |CD| > {rule.blowup:g} at iteration {int(iterations[i])}", n)
    if n < rule.min_iterations or len(cl) < rule.window:
        return Verdict("running", f"iteration {n}", n)
    spreads = relative_spreads(cl, cd, rule)
    if max(spreads) < rule.tolerance:
        return Verdict(CONVERGED, f"CL, CD changed by {spreads[0]:.2e}, {spreads[1]:.2e} (relative) over the last "
                       f"{rule.window} iterations; tolerance {rule.tolerance:g}", n)
    return Verdict("running", f"iteration {n}: spreads {spreads[0]:.2e}, {spreads[1]:.2e}", n)


def relative_spreads(cl: np.ndarray, cd: np.ndarray, rule: Convergence) -> tuple[float, float]:
    """(max - min) / max(|mean|, floor) of CL and CD over the last ``rule.window`` values."""
    out = []
    for values, floor in ((cl, rule.cl_floor), (cd, rule.cd_floor)):
        w = np.asarray(values[-rule.window:], dtype=float)
        out.append(float(np.ptp(w) / max(abs(w.mean()), floor)))
    return out[0], out[1]


@dataclass
class SolverRun:
    """Outcome of one solver run; ``history`` holds the total coefficients per iteration."""

    status: str
    message: str
    iterations: int
    wall_time_s: float
    history: dict = field(default_factory=dict)
    bounded: dict = field(default_factory=dict)  #: iterations with a bounded turbulence field, per field


def _set_stop_at(case_dir: Path, value: str, end_time: int | None = None) -> None:
    path = case_dir / "system" / "controlDict"
    text = re.sub(r"^stopAt\s+\w+;", f"stopAt          {value};", path.read_text(), flags=re.MULTILINE)
    if end_time is not None:
        for key in ("endTime", "writeInterval"):
            text = re.sub(rf"^{key}\s+\S+;", f"{key:<16}{int(end_time)};", text, flags=re.MULTILINE)
    save_text(path, text)  # a unique staging name: two stop requests never share a temporary file
    future = time.time() + 1.0  # a newer stamp than the solver's last read
    os.utime(path, (future, future))


def _set_write_interval(case_dir: Path, every: int) -> None:
    path = case_dir / "system" / "controlDict"
    text = re.sub(r"^writeInterval\s+\S+;", f"writeInterval   {int(every)};", path.read_text(), flags=re.MULTILINE)
    save_text(path, text)


def _clean(case_dir: Path) -> None:
    import shutil

    for child in case_dir.iterdir():
        name = child.name
        if name.startswith("processor") or name == "postProcessing" or (name.replace(".", "", 1).isdigit()
                                                                        and name != "0"):
            shutil.rmtree(child, ignore_errors=True)


def latest_iteration(case_dir: str | Path) -> int:
    """The latest written iteration of a case (its own time folders or ``processor0``'s), 0 if none."""
    case = Path(case_dir)
    best = 0
    for root in (case, case / "processor0"):
        if root.is_dir():
            for child in root.iterdir():
                if child.is_dir() and child.name.isdigit():
                    best = max(best, int(child.name))
    return best


def run_solver(case_dir: str | Path, rule: Convergence, *, n_procs: int = 1, poll_s: float = 2.0,
               timeout_s: float | None = None, reconstruct: bool = True, resume: bool = False,
               write_every: int | None = None, on_poll=None) -> SolverRun:
    """Run ``simpleFoam`` in ``case_dir`` (serial, or ``mpirun -np n_procs`` with hierarchical
    decomposition), stopping on force-coefficient convergence. Logs: ``log.decomposePar``,
    ``log.simpleFoam``, ``log.reconstructPar``. Never raises for a diverged or unconverged run:
    the status says so; raises :class:`AeroDataError` only when a tool cannot be started.

    ``resume``: go on from the latest written iteration (``startFrom latestTime``; the force
    histories of the earlier runs are kept and read as one). ``write_every``: write the fields
    every so many iterations (only the latest set is kept), so that a killed run can resume.
    ``on_poll(iteration, history, verdict, elapsed_s)`` is called at every poll (progress).
    Ctrl-C (KeyboardInterrupt) asks the solver to write and stop (``writeNow``), waits for it up to
    a minute, and is raised again: the case can then be resumed from that iteration.
    """
    case = Path(case_dir)
    resume = resume and latest_iteration(case) > 0
    if resume:  # keep the earlier runs' logs as log.simpleFoam.1, .2, ...
        k = 1
        while (case / f"log.simpleFoam.{k}").exists():
            k += 1
        if (case / "log.simpleFoam").exists():
            (case / "log.simpleFoam").rename(case / f"log.simpleFoam.{k}")
    else:
        _clean(case)
    _set_stop_at(case, "endTime", rule.max_iterations)
    if write_every:
        _set_write_interval(case, write_every)
    if n_procs > 1 and not (resume and (case / "processor0").is_dir()):
        foam.run_tool(["decomposePar", "-force"], case, "log.decomposePar", timeout_s=600)
    cmd = foam.mpi_command("simpleFoam", n_procs) + ["-case", str(case)]
    start = time.monotonic()
    log = open(case / "log.simpleFoam", "w")  # the solver's own output, streamed as it runs
    try:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=foam.foam_env(), start_new_session=True)
    except OSError as exc:
        log.close()
        raise AeroDataError(f"cannot start {' '.join(cmd)}: {exc}") from None
    verdict = Verdict("running", "started", 0)
    stop_requested = None
    try:
        while True:
            finished = proc.poll() is not None
            hist = read_coefficients(case, "coeffs_total")
            if hist is not None and len(hist["iteration"]):
                verdict = judge(hist["iteration"], hist["Cl"], hist["Cd"], rule)
            if finished:
                break
            if verdict.state == DIVERGED:
                _kill(proc)
                break
            if verdict.state == CONVERGED and stop_requested is None:
                _set_stop_at(case, "writeNow")
                stop_requested = time.monotonic()
            if stop_requested is not None and time.monotonic() - stop_requested > 120:
                _kill(proc)  # the solver did not pick up writeNow; the data are still complete
                break
            if timeout_s is not None and time.monotonic() - start > timeout_s:
                _kill(proc)
                verdict = Verdict(NOT_CONVERGED, f"stopped after the time limit of {timeout_s:g} s; {verdict.message}",
                                  verdict.iterations)
                break
            if on_poll is not None and hist is not None and len(hist["iteration"]):
                on_poll(verdict.iterations, hist, verdict, time.monotonic() - start)
            time.sleep(poll_s)
    except KeyboardInterrupt:
        _set_stop_at(case, "writeNow")  # a clean stop: the fields of this iteration are written
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            pass
        raise
    finally:
        if proc.poll() is None:
            _kill(proc)
        log.close()
    wall = time.monotonic() - start
    text = (case / "log.simpleFoam").read_text(errors="replace")
    hist = read_coefficients(case, "coeffs_total") or {}
    if verdict.state not in (CONVERGED, DIVERGED, NOT_CONVERGED):
        if proc.returncode != 0 or "FOAM FATAL" in text:
            fpe = re.search(r"sigFpe::sigHandler|signal 8 \(Floating point exception\)|Floating point exception \(core",
                            text)
            crash = "floating point exception" if fpe else "a fatal error"
            verdict = Verdict(DIVERGED if crash.startswith("floating") else FAILED,
                              f"simpleFoam stopped with {crash} (exit code {proc.returncode}) at iteration "
                              f"{verdict.iterations}; see {case / 'log.simpleFoam'}", verdict.iterations)
        else:
            verdict = Verdict(NOT_CONVERGED, f"reached {verdict.iterations} iterations (max {rule.max_iterations}) "
                              f"without converging: {verdict.message}", verdict.iterations)
    if verdict.state == CONVERGED and n_procs > 1 and reconstruct:
        try:
            foam.run_tool(["reconstructPar", "-latestTime"], case, "log.reconstructPar", timeout_s=600)
        except AeroDataError:
            pass  # the forces are complete; only the field maps need the reconstructed fields
        else:
            import shutil

            for proc_dir in case.glob("processor*"):
                shutil.rmtree(proc_dir, ignore_errors=True)  # the reconstructed fields are in the case
    return SolverRun(verdict.state, verdict.message, verdict.iterations, wall, hist, bounded_iterations(text))


def _kill(proc: subprocess.Popen) -> None:
    """Stop the solver (and mpirun's ranks: they share its session)."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=20)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
