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


if __name__ == "__main__":
    main()
