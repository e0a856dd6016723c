"""Command line interface: a thin layer over the library (entry point `vibrobed`)."""

from __future__ import annotations

import json
import sys
import traceback

import click

from vibrobed import __version__
from vibrobed.figures import FIGURES  # names only (matplotlib is imported when a figure is made)

# Errors whose message is written for the user (a bad field, a missing file, a stuck run): the
# message alone is the line. Anything else escaping a command is a bug: its type is named too.
_USER_ERRORS = (ValueError, RuntimeError, OSError)


def _one_line(err: BaseException) -> str:
    """The message of `err` on one line ("invalid configuration:\n  a: x\n  b: y" -> "...: a: x; b: y")."""
    head, *rest = str(err).splitlines() or [""]
    text = " ".join([head, "; ".join(r.strip() for r in rest if r.strip())]).strip()
    if isinstance(err, KeyError) or not isinstance(err, _USER_ERRORS) or not text:
        text = f"{type(err).__name__}: {text}".rstrip(": ")
        text += " (this is a bug in vibrobed; `vibrobed --debug ...` shows the traceback)"
    return text


class _Main(click.Group):
    """The `vibrobed` group: whatever a command raises becomes one `Error:` line on stderr and exit
    status 1; with `--debug` the traceback is shown as well."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.Abort):  # a normal exit, Ctrl-C
            raise
        except click.ClickException as err:  # already one line; --debug: the traceback of its cause
            cause = err.__cause__ or err.__context__
            if ctx.params.get("debug") and cause is not None:
                traceback.print_exception(cause, file=sys.stderr)
            raise
        except Exception as err:
            if ctx.params.get("debug"):
                raise
            raise click.ClickException(_one_line(err)) from err


@click.group(cls=_Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="vibrobed")
@click.option("--debug", is_flag=True, help="On an error, show the full traceback (not just the one-line message).")
def main(debug: bool) -> None:
    """vibrobed: kinetic theory and event-driven simulation of vibro-fluidised granular beds."""


def _executor_options(what: str, waiting: str):
    """The --workers / --serial / --scheduler / --worker-timeout options of reproduce and sweep."""
    options = [
        click.option("--workers", type=click.IntRange(min=1), default=None,
                     help=f"local worker processes for {what} [number of CPUs]"),
        click.option("--serial", is_flag=True, help=f"run {what} in this process (no pool)"),
        click.option("--scheduler", default=None, metavar="ADDRESS",
                     help=f"run {what} on this Dask scheduler, e.g. tcp://host:8786 (needs vibrobed[dask])"),
        click.option("--worker-timeout", type=click.FloatRange(min=0, min_open=True), default=None, metavar="SECONDS",
                     help=f"with --scheduler: fail the waiting {waiting} after this long without any Dask worker [60]"),
    ]

    def decorate(fn):
        for option in reversed(options):
            fn = option(fn)
        return fn

    return decorate


def _executor(serial: bool, scheduler: str | None):
    """(executor, client) for run_sweep from --serial / --scheduler: the Dask client is both, and
    an unreachable scheduler is one line naming --scheduler after a short connect timeout."""
    if scheduler is None:
        return ("serial" if serial else None), None
    from vibrobed.sweep import connect_scheduler

    try:
        client = connect_scheduler(scheduler)
    except (ImportError, ValueError, OSError) as err:
        raise click.ClickException(f"--scheduler: {err}") from err
    return client, client


@main.command()
def info() -> None:
    """Print the package and engine versions and the engine's source identity as JSON."""
    from vibrobed import _engine, engine_identity

    click.echo(json.dumps({"vibrobed": __version__, "engine": _engine.version(), "engine_identity": engine_identity()}))


# --- theory, figures, reproduce (owner: theory) ------------------------------------------------
# The names vibrobed.theory accepts, spelt out so that `vibrobed --help` need not import numpy
# (tests/cli/test_theory_cli.py checks them against vibrobed.theory).
CLOSURE_NAMES = ("paper", "verlet-levesque", "henderson", "ideal")
DRIVE_NAMES = ("symmetric-sawtooth", "asymmetric-sawtooth", "sine")
MODEL_NAMES = ("dense", "dilute", "hydro", "hydro-aniso")
SOURCE_NAMES = ("auto", "paper", "rising-floor")
HYDRO_TOPS = ("navier-stokes", "knudsen")
HYDRO_FLOORS = ("two-stream", "kinetic", "leading")
HYDRO_TRANSPORTS = ("enskog", "dilute")
HYDRO_COLLISIONS = ("local", "nonlocal", "nonlocal-grad")
_THEORY_ROWS = [
    ("T0", "temperature per velocity component"),
    ("epsilon", "U0^2 / T0"),
    ("nu0", "area fraction at the floor (z = 0)"),
    ("h", "centre of mass"),
    ("h0", "centre of mass at rest (close packing)"),
    ("x", "2 (h - h0) / sigma"),
    ("S", "energy input per unit width"),
    ("D", "dissipation per unit width"),
    ("Cpp", "D / ((1-e) N^2 sigma g sqrt(T0/2))"),
    ("decay_length", "T0 / g"),
]
_HYDRO_ROWS = [
    ("T", "number-weighted mean temperature"),
    ("T_floor", "temperature at the floor"),
    ("T_min", "temperature minimum"),
]


def _theory_config(path):
    """Parameters from a TOML file: a [theory] table, or a simulation config ([system], [physics], [drive])."""
    from vibrobed.config import ConfigError, read_toml

    try:
        data = read_toml(path)
    except ConfigError as err:
        raise click.ClickException(str(err)) from None
    if "theory" in data:
        return _theory_table(dict(data["theory"]))
    out = {}
    system, physics, drive = data.get("system", {}), data.get("physics", {}), data.get("drive", {})
    if "n_disks" in system and "width" in system:
        out["N"] = system["n_disks"] / system["width"]
    for key in ("sigma", "g", "e", "mu"):
        if key in physics:
            out[key] = physics[key]
    if "waveform" in drive:
        out["drive"] = drive["waveform"]
    if "U0" in drive:
        out["U0"] = drive["U0"]
    return out


def _theory_table(table: dict) -> dict:
    """The [theory] table, its keys checked against the parameters of `vibrobed.theory.solve`."""
    import inspect as _inspect

    from vibrobed.theory import solve

    allowed = [p for p in _inspect.signature(solve).parameters if p != "hydro"] + ["top", "transport", "floor", "rtol",
                                                                                   "collisions"]
    unknown = [k for k in table if k not in allowed]
    if unknown:
        raise click.ClickException(f"theory.{unknown[0]}: unknown parameter; allowed: {', '.join(allowed)}")
    return table


@main.command()
@click.option("--N", "N", type=float, help="disks per unit width (N sigma = number of layers)")
@click.option("--g", "g", type=float, help="gravity")
@click.option("--e", "e", type=float, help="coefficient of restitution, in (0, 1]")
@click.option("--U0", "U0", type=float, help="floor velocity amplitude")
@click.option("--U2", "U2", type=float, help="mean square floor velocity <U^2> (instead of U0)")
@click.option("--drive", type=click.Choice(DRIVE_NAMES),
              default=None, help="floor waveform [symmetric-sawtooth]")
@click.option("--closure", type=click.Choice(CLOSURE_NAMES), default=None,
              help="equation-of-state closure [paper]")
@click.option("--model", type=click.Choice(MODEL_NAMES), default=None, help="theory [dense]")
@click.option("--source", type=click.Choice(SOURCE_NAMES), default=None,
              help="energy source: paper S0, rising-floor S = N g U0 (asymmetric sawtooth), auto [auto]")
@click.option("--mu", type=float, default=None, help="linear drag coefficient (selects viscous dissipation)")
@click.option("--sigma", type=float, default=None, help="disk diameter [1]")
@click.option("--top", type=click.Choice(HYDRO_TOPS), default=None,
              help="model hydro: the rarefied top [navier-stokes]")
@click.option("--floor", type=click.Choice(HYDRO_FLOORS), default=None,
              help="floor input: the paper's leading S0, kinetic (all orders in U0/T^(1/2)), two-stream (hydro-aniso)"
                   " [hydro: leading, hydro-aniso: two-stream]")
@click.option("--transport", type=click.Choice(HYDRO_TRANSPORTS), default=None,
              help="model hydro: Enskog (dense) or Boltzmann (dilute) coefficients [enskog]")
@click.option("--collisions", type=click.Choice(HYDRO_COLLISIONS), default=None,
              help="models hydro, hydro-aniso: collisions at one height, or Enskog's between heights (the layered"
                   " dense bottom; seconds per state); hydro-aniso also nonlocal-grad: with Grad's heat-flux velocity"
                   " distribution (about a second) [local]")
@click.option("--config", "config", type=click.Path(exists=True, dir_okay=False),
              help="TOML file: a [theory] table or a simulation config; options override it")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def theory(config, as_json, **options):
    """Solve the leading-order theory of a vibro-fluidised bed (Sunthar & Kumaran)."""
    from vibrobed.theory import InfeasibleBedError, TheoryInputError, solve

    params = _theory_config(config) if config else {}
    params.update({k: v for k, v in options.items() if v is not None})
    for required in ("N", "g"):
        if required not in params:
            raise click.UsageError(f"missing --{required}")
    try:
        sol = solve(**params)
    except (TheoryInputError, InfeasibleBedError) as err:
        raise click.ClickException(str(err)) from None
    if as_json:
        click.echo(json.dumps(sol.to_dict()))
        return
    from rich.console import Console
    from rich.table import Table

    e_text = "-" if sol.e is None else f"{sol.e:g}"
    mu_text = "" if sol.mu is None else f", mu = {sol.mu:g}"
    table = Table(title=(f"{sol.model} theory, closure {sol.closure}: N = {sol.N:g}, g = {sol.g:g}, e = {e_text}, "
                         f"U0 = {sol.U0:g} ({sol.drive}, source {sol.source}), sigma = {sol.sigma:g}{mu_text}"))
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("meaning")
    rows = _THEORY_ROWS + (_HYDRO_ROWS if sol.model in ("hydro", "hydro-aniso") else [])
    rows += [("Tx", "mean horizontal temperature"), ("Ty", "mean vertical temperature")] if hasattr(sol, "Tx") else []
    for key, meaning in rows:
        value = getattr(sol, key)
        table.add_row(key, "nan" if value != value else f"{value:.10g}", meaning)
    console = Console()
    console.print(table)
    for w in sol.warnings:
        console.print(f"[yellow]warning:[/yellow] {w}")


@main.command()
@click.argument("name", type=click.Choice(list(FIGURES)))
@click.option("-o", "--output", "output", required=True, type=click.Path(dir_okay=False),
              help="output file (.png, .pdf or .svg)")
@click.option("--closure", type=click.Choice(CLOSURE_NAMES), default="paper",
              show_default=True)
def figure(name, output, closure):
    """Draw one of the paper's figures (theory lines) into a file."""
    from vibrobed import figures

    if not output.lower().endswith((".png", ".pdf", ".svg")):
        raise click.BadParameter("must end in .png, .pdf or .svg", param_hint="-o/--output")
    fig = figures.make(name, closure=closure)
    try:
        path = figures.save(fig, output)
    except OSError as err:  # e.g. a parent that is a file
        raise click.ClickException(f"-o/--output {output}: {err.strerror or err}") from err
    click.echo(str(path))


@main.command()
@click.option("-o", "--output", "output", default="results", show_default=True, type=click.Path(file_okay=False),
              help="output directory")
@click.option("--quick/--full", default=True, show_default=True,
              help="quick: PNG figures, small beds (minutes); full: also PDF, denser scans, publication statistics")
@click.option("--theory-only", is_flag=True, help="skip the simulations: theory lines only")
@click.option("--smoke", is_flag=True, help="tiny simulations (seconds) to check the pipeline; not statistics")
@click.option("--hydro/--no-hydro", default=True, show_default=True,
              help="draw the hydrodynamic model (T(z), heat conduction) on the figures and compare it in the report")
@_executor_options("the simulations", "beds")
def reproduce(output, quick, theory_only, smoke, hydro, workers, serial, scheduler, worker_timeout):
    """Reproduce the paper: figures with theory lines and our simulation points, CSVs, summary.json,
    and report.md / report.html (theory against simulation, with comparison.csv).

    Finished beds are stored under OUTPUT/sweep/ and reused by the next run into the same directory.
    """
    from vibrobed.figures.pipeline import reproduce as run

    if theory_only and smoke:
        raise click.UsageError("--theory-only and --smoke exclude each other")
    if sum([serial, scheduler is not None, workers is not None]) > 1:
        raise click.UsageError("give at most one of --serial, --scheduler, --workers")
    if worker_timeout is not None and scheduler is None:
        raise click.UsageError("--worker-timeout needs --scheduler")
    executor, client = _executor(serial, scheduler)
    try:
        ctx = run(output, quick=quick, simulate=not theory_only, plan="smoke" if smoke else None, executor=executor,
                  max_workers=workers, worker_timeout=worker_timeout, hydro=hydro,
                  progress=lambda stage: click.echo(f"[{stage}]", err=True), log=lambda msg: click.echo(msg, err=True),
                  options=dict(click.get_current_context().params))
    except OSError as err:  # e.g. an output directory that cannot be created
        raise click.ClickException(f"-o/--output {output}: {err.strerror or err}") from err
    finally:
        if client is not None:
            client.close()
    for path in ctx.files:
        click.echo(str(path))
    failed = ctx.sim_report.get("failed", [])
    if failed:
        raise click.ClickException(f"{len(failed)} simulation point(s) failed (they are retried by the next run "
                                   f"into {output}): " + _failures(failed))


def _failures(failed: list[dict]) -> str:
    """'a, b: error X; c: error Y': points with the same error (e.g. a cluster without workers) share it."""
    by_error: dict[str, list[str]] = {}
    for f in failed:
        by_error.setdefault(f["error"], []).append(f["name"])
    parts = []
    for error, names in by_error.items():
        shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
        parts.append(f"{shown}: {error}")
    return "; ".join(parts)


# --- command `sweep` (sweep engine: vibrobed.sweep.spec, .directory, .table) ------------------------
@main.command("sweep")
@click.argument("spec_path", metavar="SPEC.toml", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "output", required=True, type=click.Path(file_okay=False),
              help="output directory: the store (OUTPUT/store) and results.csv / results.parquet")
@_executor_options("the points", "points")
@click.option("--no-progress", is_flag=True,
              help="no progress bar, one line per point instead (also when not on a terminal)")
@click.option("--dry-run", is_flag=True, help="print the expanded points and their seeds; run nothing")
@click.option("--no-plots", is_flag=True, help="do not draw OUTPUT/plots/<axis>.png (each observable against the axis)")
def sweep_command(spec_path, output, workers, serial, scheduler, worker_timeout, no_progress, dry_run, no_plots):
    """Run the [base] config of SPEC.toml over its [axes] (grid or zip, with replicas) into OUTPUT.

    Every point is validated before anything runs. Finished points are kept in OUTPUT/store and
    reused by the next run into OUTPUT; failed points are reported and run again next time. At the
    end every observable is drawn against every axis with the theory into OUTPUT/plots/ (`vibrobed
    plot OUTPUT` draws them again).
    """
    from pathlib import Path

    from vibrobed.progress import SweepProgress
    from vibrobed.sweep import load_spec, run_spec

    if sum([serial, scheduler is not None, workers is not None]) > 1:
        raise click.UsageError("give at most one of --serial, --scheduler, --workers")
    if worker_timeout is not None and scheduler is None:
        raise click.UsageError("--worker-timeout needs --scheduler")
    spec = load_spec(spec_path)  # a SpecError names the table, axis or point: one line (_Main)
    if dry_run:
        click.echo(_spec_listing(spec))
        return
    executor, client = _executor(serial, scheduler)
    extra = {} if worker_timeout is None else {"worker_timeout": worker_timeout}
    try:
        with SweepProgress(len(spec.points), enabled=False if no_progress else None) as bar:
            def report(point, r):
                bar.advance(r.ok, r.cached)
                how = "stored" if r.cached else (f"{r.wall_seconds:.1f} s" if r.wall_seconds is not None else "")
                if not bar.enabled:
                    bar.note(f"[{bar.done}/{bar.total}] {point.name}: {r.status} {how}".rstrip()
                             + (f" - {r.error}" if r.error else ""))
                elif not r.ok:
                    bar.note(f"{point.name}: failed - {r.error}")

            res = run_spec(spec, output, executor=executor, max_workers=workers, on_result=report,
                           plots=not no_plots, **extra)
    except OSError as err:  # e.g. an output directory that cannot be created
        raise click.ClickException(f"-o/--output {output}: {err.strerror or err}") from err
    except KeyboardInterrupt:
        click.echo(f"interrupted: the finished points are kept in {Path(output) / 'store'}; the same command "
                   "continues the sweep", err=True)
        raise click.Abort() from None
    finally:
        if client is not None:
            client.close()
    for path in [*res.tables, *res.plots]:
        click.echo(str(path))
    n_ok = len(res.sweep) - len(res.failed)
    click.echo(f"{len(res.sweep)} runs: {n_ok} ok ({res.n_cached} from the store), {len(res.failed)} failed; "
               f"{res.wall_seconds:.1f} s", err=True)
    if res.failed:
        raise click.ClickException(f"{len(res.failed)} point(s) failed (they are run again by the next sweep into "
                                   f"{output}): " + _failures([{"name": r.name, "error": r.error} for r in res.failed]))


def _spec_listing(spec) -> str:
    """The expanded points of a spec, one line per run (point number as in the spec's errors)."""
    import pandas as pd

    rows = [{"point": p.index + 1, **p.values, "replica": p.replica, "seed": p.seed} for p in spec.points]
    head = (f"{spec.source}: {spec.n_points} point(s) x {spec.replicas} replica(s) = {len(spec.points)} run(s)"
            f" (mode {spec.mode})")
    return head + "\n" + pd.DataFrame(rows).to_string(index=False)


# ---------------------------------------------------------------- output files (io): inspect, snapshot, movie, export
@main.command()
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the description as one JSON object.")
def inspect(file: str, as_json: bool) -> None:
    """Summarise an H5MD output FILE: parameters, frames, time range, observables."""
    from vibrobed.io import describe, format_description

    try:
        d = describe(file)
    except (OSError, ValueError, KeyError) as exc:  # the reader's messages name the file
        raise click.ClickException(str(exc)) from exc
    click.echo(json.dumps(d, default=str) if as_json else format_description(d))


@main.command()
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--out", required=True, type=click.Path(dir_okay=False), help="Picture file (.png, .pdf, .svg).")
@click.option("--frame", default=-1, show_default=True, help="Frame index (negative counts from the end).")
@click.option("--dpi", default=150, show_default=True)
@click.option("--strips", default=0, show_default=True, help="Cut a wide bed into this many stacked strips (0 = automatic).")
def snapshot(file: str, out: str, frame: int, dpi: int, strips: int) -> None:
    """Draw one frame of FILE: disks coloured by speed, the floor line."""
    from vibrobed.io.pictures import snapshot as draw

    try:
        click.echo(draw(file, out, frame=frame, dpi=dpi, strips=strips))
    except (OSError, ValueError, IndexError) as exc:
        raise click.ClickException(str(exc)) from exc


@main.command()
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--out", required=True, type=click.Path(dir_okay=False), help="Movie file (.gif, or .mp4 with ffmpeg).")
@click.option("--fps", default=10.0, show_default=True)
@click.option("--stride", default=1, show_default=True, help="Use every n-th frame.")
@click.option("--max-frames", default=None, type=int, help="Stop after this many frames.")
@click.option("--dpi", default=80, show_default=True)
@click.option("--strips", default=0, show_default=True, help="Cut a wide bed into this many stacked strips (0 = automatic).")
def movie(file: str, out: str, fps: float, stride: int, max_frames: int | None, dpi: int, strips: int) -> None:
    """Animate the frames of FILE."""
    from vibrobed.io.pictures import movie as animate

    try:
        n = animate(file, out, fps=fps, stride=stride, max_frames=max_frames, dpi=dpi, strips=strips)
    except (OSError, ValueError, RuntimeError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(f"{out}: {n} frames")


@main.command()
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("-o", "--out", required=True, type=click.Path(dir_okay=False), help="Output: .xyz/.extxyz or .gsd.")
@click.option("--frame", "frames", multiple=True, type=int, help="Frame index to export (repeatable; default all).")
@click.option("--overwrite", is_flag=True, help="Replace an existing output file.")
def export(file: str, out: str, frames: tuple[int, ...], overwrite: bool) -> None:
    """Export the frames of FILE for OVITO (extended XYZ or GSD)."""
    from vibrobed.io import export as do_export

    try:
        n = do_export(file, out, list(frames) if frames else None, overwrite=overwrite)
    except (OSError, ValueError, RuntimeError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(f"{out}: {n} frames")


@main.command()
@click.argument("file", type=click.Path(exists=True))
@click.option("-o", "--out", default=None, type=click.Path(),
              help="Picture file (.png, .pdf, .svg) for a run FILE; for a sweep directory, the directory of "
                   "its plots [FILE/plots].")
@click.option("--closure", type=click.Choice(CLOSURE_NAMES), default="paper", show_default=True,
              help="closure of the dense theory drawn against a bed run")
@click.option("--overwrite", is_flag=True, help="Replace an existing picture file (a sweep's plots are always redrawn).")
def plot(file: str, out: str | None, closure: str, overwrite: bool) -> None:
    """Draw a run FILE: profiles and time series against the theory (bed), time series (box).

    FILE may also be the directory of `vibrobed sweep`: every observable of its results.csv against
    every axis, with the theory, one PNG per axis (OUT/<axis>.png).
    """
    from pathlib import Path

    if Path(file).is_dir():
        from vibrobed.figures.sweep_plot import load, plot as draw_sweep

        if closure != "paper":
            raise click.UsageError("--closure is for a run file; a sweep's theory is that of its results.csv")
        if not load(file).axes:  # a ValueError names a directory that is not a sweep's (one line)
            raise click.ClickException(f"{file}: the sweep has no axes; there is nothing to draw against")
        for path in draw_sweep(file, out):
            click.echo(str(path))
        return
    from vibrobed.figures.run_plot import plot as draw

    if out is None:
        raise click.UsageError("-o/--out FILE.png is needed for a run file")
    try:
        click.echo(str(draw(file, out, closure=closure, overwrite=overwrite)))
    except (OSError, ValueError) as exc:  # the messages name the file and what is missing
        raise click.ClickException(str(exc)) from exc


# --- command `run` (engine + runner) ----------------------------------------------------------
@main.command("run")
@click.argument("config_path", metavar="CONFIG.toml", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the summary as one JSON object.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="H5MD output file (frames, observables, profiles, summary); checkpoints go to FILE.ckpt.")
@click.option("--resume", is_flag=True, help="Continue the run of --out from its checkpoint, appending to it.")
@click.option("--overwrite", is_flag=True, help="Replace an existing --out file (and its checkpoint).")
@click.option("--no-progress", is_flag=True, help="No progress bar (it is off anyway when not on a terminal).")
@click.option("--checkpoint-every", type=float, default=None,
              help="Simulated time between checkpoints (sets run.checkpoint_every) [10 x sample_every].")
def run_command(config_path: str, as_json: bool, out: str | None, resume: bool, overwrite: bool,
                no_progress: bool, checkpoint_every: float | None) -> None:
    """Run one simulation described by CONFIG.toml and print its summary."""
    from vibrobed.runner import run

    if resume and overwrite:
        raise click.UsageError("--resume and --overwrite exclude each other")
    if resume and out is None:
        raise click.UsageError("--resume needs --out FILE.h5 (the output of the run to continue)")
    # a failure (bad config, damaged checkpoint, stuck engine) becomes one line in _Main.invoke
    result = run(config_path, out, resume=resume, overwrite=overwrite, checkpoint_every=checkpoint_every,
                 progress=False if no_progress else None)
    summary = dict(result.summary)
    summary["cpu_seconds"] = result.cpu_seconds
    if as_json:
        click.echo(json.dumps(summary))
    else:
        for key, value in summary.items():
            click.echo(f"{key:>24}: {value}")


if __name__ == "__main__":
    main()
