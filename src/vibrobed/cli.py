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


# --- command `run` (engine) -------------------------------------------------------------------
@main.command("run")
@click.argument("config_path", metavar="CONFIG.toml", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the summary as one JSON object.")
def run_command(config_path: str, as_json: bool) -> None:
    """Run one simulation described by CONFIG.toml and print its summary."""
    from vibrobed.config import ConfigError
    from vibrobed.simulation import Simulation, SimulationStuck

    try:
        sim = Simulation(config_path)
        summary = sim.run_config()
    except ConfigError as err:
        raise click.ClickException(str(err)) from None
    except SimulationStuck as err:
        raise click.ClickException(str(err)) from None
    if as_json:
        click.echo(json.dumps(summary))
    else:
        for key, value in summary.items():
            click.echo(f"{key:>16}: {value}")


if __name__ == "__main__":
    main()
