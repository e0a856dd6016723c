"""Command line interface: a thin layer over the library (entry point `vibrobed`)."""

from __future__ import annotations

import json

import click

from vibrobed import __version__


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="vibrobed")
def main() -> None:
    """vibrobed: kinetic theory and event-driven simulation of vibro-fluidised granular beds."""


@main.command()
def info() -> None:
    """Print the package and engine versions as JSON."""
    from vibrobed import _engine

    click.echo(json.dumps({"vibrobed": __version__, "engine": _engine.version()}))


# ---------------------------------------------------------------- output files (io): inspect, snapshot, movie, export
@main.command()
@click.argument("file", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the description as one JSON object.")
def inspect(file: str, as_json: bool) -> None:
    """Summarise an H5MD output FILE: parameters, frames, time range, observables."""
    from vibrobed.io import describe, format_description

    try:
        d = describe(file)
    except (OSError, ValueError, KeyError) as exc:
        raise click.ClickException(f"{file}: {exc}") from exc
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
def export(file: str, out: str, frames: tuple[int, ...]) -> None:
    """Export the frames of FILE for OVITO (extended XYZ or GSD)."""
    from vibrobed.io import export as do_export

    try:
        n = do_export(file, out, list(frames) if frames else None)
    except (OSError, ValueError, RuntimeError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(f"{out}: {n} frames")


if __name__ == "__main__":
    main()
