"""`Simulation`: one event-driven run (box or bed) built from a validated config.

The C++ engine (`vibrobed._engine.Engine`) does the events; this module builds the seeded
initial state, drives the engine between synchronisation points and turns its cumulative
counters into observables. Every `run(until=t)` ends with all disks synchronised at t and the
event queue rebuilt from the state alone, so a run resumed from `get_state()` at such a point
continues bit for bit.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from vibrobed import _engine
from vibrobed.analysis import BedAccumulator, default_z_edges, engine_counters
from vibrobed.config import Config, ConfigError, load_config, parse_config
from vibrobed.theory import rest_height  # re-exported: h0 of DESIGN.md

__all__ = ["Simulation", "Snapshot", "SimulationStuck", "box_length", "triangular_lattice", "bed_lattice", "rest_height"]

SimulationStuck = _engine.SimulationStuck

Callback = Callable[["Simulation"], None]


@dataclass(frozen=True)
class Snapshot:
    """Cumulative engine counters at one time; observables over a window are differences."""

    time: float
    counters: dict[str, int]
    accumulators: dict[str, float]
    energy: float


def box_length(n_disks: int, phi: float, sigma: float = 1.0) -> float:
    """Side of the square periodic box holding n disks of diameter sigma at area fraction phi."""
    return math.sqrt(n_disks * math.pi * sigma**2 / (4.0 * phi))


def triangular_lattice(n: int, length: float, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """n sites of a (slightly distorted) triangular lattice filling a square periodic box.

    Rows alternate by half a spacing, so the number of rows is even; surplus sites stay empty.
    Raises ConfigError if neighbouring sites are closer than a diameter.
    """
    nx = max(1, round(math.sqrt(n * math.sqrt(3.0) / 2.0)))
    ny = -(-n // nx)
    ny += ny % 2
    ax, ay = length / nx, length / ny
    nearest = min(ax, math.hypot(0.5 * ax, ay), ay * 2.0)
    if nearest < sigma * (1.0 + 1e-9):
        raise ConfigError(
            f"system.phi: {n} disks do not fit a triangular lattice in a box of side {length:g} "
            f"(nearest sites {nearest:.4g} < diameter); lower phi"
        )
    k = np.arange(n)
    row, col = k // nx, k % nx
    x = (col + 0.5 * (row % 2) + 0.25) * ax
    y = (row + 0.5) * ay
    return np.mod(x, length), np.mod(y, length)


def bed_lattice(n: int, width: float, sigma: float, floor_top: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A loose lattice above the highest floor position: rows of spacing >= 1.1 sigma, each row
    shifted by a random offset (seeded), first row a tenth of a diameter above the floor band."""
    per_row = int(width // (1.1 * sigma))
    if per_row < 1:
        raise ConfigError(f"system.width: {width:g} is narrower than one disk (sigma = {sigma:g})")
    dx = width / per_row
    dy = 1.1 * sigma
    k = np.arange(n)
    row, col = k // per_row, k % per_row
    offset = rng.uniform(0.0, dx, size=int(row.max()) + 1)
    x = np.mod((col + 0.5) * dx + offset[row], width)
    y = floor_top + 0.6 * sigma + row * dy
    return x, y


def maxwell_velocities(n: int, T: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian velocities with zero total momentum and exactly temperature T per component."""
    v = rng.normal(size=(n, 2))
    v -= v.mean(axis=0)
    if n == 1:
        v[:] = rng.normal(size=(1, 2))  # one disk: nothing to balance against
    t_now = 0.5 * float(np.sum(v * v)) / n
    return v * math.sqrt(T / t_now)


class Simulation:
    """One event-driven hard-disk simulation (`box` or `bed` of DESIGN.md).

    >>> sim = Simulation({"system": {"kind": "box", "n_disks": 400, "phi": 0.3}})
    >>> sim.run(collisions=10_000)
    """

    def __init__(self, config: Config | dict[str, Any] | str | Path):
        if isinstance(config, (str, Path)):
            config = load_config(config)
        self.config: Config = parse_config(config)
        self.callbacks: list[Callback] = []
        c = self.config
        sigma, n = c.physics.sigma, c.system.n_disks
        rng = np.random.default_rng(c.run.seed)
        r = np.full(n, 0.5 * sigma)
        if c.system.kind == "box":
            L = box_length(n, c.system.phi, sigma)
            x, y = triangular_lattice(n, L, sigma)
            v = maxwell_velocities(n, c.physics.T, rng)
            self.width, self.height = L, L
            kw: dict[str, Any] = dict(geometry="box", width=L, height=L, g=0.0)
        else:
            d = c.drive_or_default
            A = d.amplitude if d.waveform != "static" else 0.0
            x, y = bed_lattice(n, c.system.width, sigma, A, rng)
            v = maxwell_velocities(n, c.physics.T, rng)
            top = float(y.max())
            lid = c.system.lid_height
            if lid is not None and top + 0.5 * sigma > lid:
                raise ConfigError(f"system.lid_height: {lid:g} is below the initial lattice top {top + 0.5 * sigma:g}")
            self.width = c.system.width
            self.height = top + 10.0 * sigma + 5.0 * c.physics.T / c.physics.g
            kw = dict(
                geometry="bed", width=self.width, height=self.height, g=c.physics.g,
                lid_height=math.inf if lid is None else lid, waveform=d.waveform, U0=d.U0, amplitude=A,
            )
        try:
            self._engine = _engine.Engine(
                e=c.physics.e, e_wall=c.physics.e_wall, tc=c.physics.tc,
                x=np.ascontiguousarray(x, dtype=float), y=np.ascontiguousarray(y, dtype=float),
                vx=np.ascontiguousarray(v[:, 0]), vy=np.ascontiguousarray(v[:, 1]), r=r, **kw,
            )
        except ValueError as err:
            raise ConfigError(f"initial state rejected: {err}") from None
        self._start = self.snapshot()

    # ------------------------------------------------------------------ running
    def run(self, until: Optional[float] = None, collisions: Optional[int] = None, *, sync: bool = True) -> None:
        """Advance to absolute time `until`, or by `collisions` pair collisions (exactly one).

        With sync (default) the run ends with every disk advanced to the final time and the
        event queue rebuilt from the state alone: a restart point (get_state() is valid there).
        sync=False (until only) skips that rebuild; observables still refer to `until`.
        """
        if (until is None) == (collisions is None):
            raise ValueError("run: give exactly one of until= (absolute time) or collisions=")
        if until is not None:
            if not math.isfinite(until) or until < self.time:
                raise ValueError(f"until: must be finite and >= the current time {self.time}")
            self._engine.run_until(float(until), sync)
        else:
            if int(collisions) < 0:
                raise ValueError("collisions: must be >= 0")
            self._engine.run_collisions(int(collisions))

    def add_callback(self, fn: Callback) -> None:
        """Call fn(sim) at every sample time of `run_config` (all disks synchronised)."""
        self.callbacks.append(fn)

    def sample_times(self) -> np.ndarray:
        """Sample times of a config run: multiples of sample_every up to equilibrate + duration,
        plus the end of equilibration (the start of the measurement window)."""
        r = self.config.run
        t_end = r.equilibrate + r.duration
        k = np.arange(1, int(math.floor(t_end / r.sample_every + 1e-9)) + 1)
        t = np.union1d(k * r.sample_every, [r.equilibrate, t_end])
        return t[t > 0]

    def sync_times(self) -> np.ndarray:
        """Synchronisation (exact restart) points of a config run: multiples of
        run.checkpoint_every (default 10 x sample_every), the end of equilibration and the end.
        A checkpoint taken at one of them resumes bit for bit."""
        r = self.config.run
        t_end = r.equilibrate + r.duration
        every = r.sync_every
        k = np.arange(1, int(math.floor(t_end / every + 1e-9)) + 1)
        t = np.union1d(k * every, [r.equilibrate, t_end])
        return t[t > 0]

    def run_config(self) -> dict[str, Any]:
        """Equilibrate, measure for `duration` with samples every `sample_every` (callbacks are
        called at each sample of the measurement window), return summary()."""
        r = self.config.run
        samples: list[Snapshot] = []
        cpu0 = _time.process_time()
        sync_set = set(self.sync_times().tolist())
        times = np.union1d(self.sample_times(), self.sync_times())
        sample_set = set(self.sample_times().tolist())
        bed = self.config.system.kind == "bed"
        self._accumulator = self.bed_accumulator() if bed else None
        measuring = False
        for t in times.tolist():
            if t <= self.time:
                continue
            self.run(until=t, sync=t in sync_set)
            if t not in sample_set:
                continue
            if bed:
                self.feed(self._accumulator)
            if not measuring and t >= r.equilibrate - 1e-12:
                measuring = True
                samples.append(self.snapshot())
                continue
            if measuring:
                samples.append(self.snapshot())
                for fn in self.callbacks:
                    fn(self)
        if not samples:
            samples.append(self.snapshot())
        self._samples = samples
        return self.summary(cpu_seconds=_time.process_time() - cpu0)

    def bed_accumulator(self, n_blocks: Optional[int] = None) -> BedAccumulator:
        """The bed observables of a config run (vibrobed.analysis.BedAccumulator): profiles on
        sigma/20 bins up to the engine's nominal height plus 20 sigma of tail, block errors from
        16 blocks, or fewer when the measurement window holds fewer samples."""
        c = self.config
        d = c.drive_or_default
        static = d.waveform == "static"
        if n_blocks is None:
            n_measured = int(np.count_nonzero(self.sample_times() >= c.run.equilibrate)) - 1
            n_blocks = min(16, n_measured)
        z_max = self.height + 20.0 * c.physics.sigma
        return BedAccumulator(
            c.system.n_disks, self.width, c.physics.sigma, c.physics.g, c.physics.e, 0.0 if static else d.U0,
            radius=self.radii(), z_edges=default_z_edges(c.physics.sigma, z_max, 0.0 if static else d.amplitude),
            measure_from=c.run.equilibrate, n_blocks=n_blocks,
        )

    def feed(self, acc: BedAccumulator, positions: Optional[np.ndarray] = None,
             velocities: Optional[np.ndarray] = None) -> None:
        """Add the current state (heights z = y - sigma/2, velocities, cumulative counters) to acc."""
        pos = self.positions() if positions is None else positions
        vel = self.velocities() if velocities is None else velocities
        acc.add_sample(self.time, pos[:, 1] - 0.5 * self.config.physics.sigma, vel,
                       engine_counters(self.counters(), self.accumulators()))

    # ------------------------------------------------------------------ state and observables
    @property
    def time(self) -> float:
        return self._engine.time

    @property
    def n_disks(self) -> int:
        return self._engine.n_disks

    @property
    def engine(self) -> "_engine.Engine":
        return self._engine

    def positions(self) -> np.ndarray:
        """Copy of the disk centres at the current time, shape (n, 2)."""
        return self._engine.positions()

    def velocities(self) -> np.ndarray:
        """Copy of the velocities at the current time, shape (n, 2)."""
        return self._engine.velocities()

    def radii(self) -> np.ndarray:
        return self._engine.radii()

    def temperature(self) -> float:
        """T = <|u - <u>|^2> / 2 (per component, m = 1)."""
        v = self.velocities()
        u = v - v.mean(axis=0)
        return 0.5 * float(np.mean(np.sum(u * u, axis=1)))

    def kinetic_energy(self) -> float:
        return self._engine.kinetic_energy()

    def total_energy(self) -> float:
        return self._engine.kinetic_energy() + self._engine.potential_energy()

    def momentum(self) -> tuple[float, float]:
        return self._engine.momentum()

    def counters(self) -> dict[str, int]:
        return self._engine.counters()

    def accumulators(self) -> dict[str, float]:
        return self._engine.accumulators()

    def check_invariants(self, tol: float = 1e-9) -> list[str]:
        """Violated invariants (overlaps beyond tol relative to contact, cells, queue); [] if none."""
        return self._engine.check_invariants(tol)

    def snapshot(self) -> Snapshot:
        return Snapshot(self.time, self.counters(), self.accumulators(), self.total_energy())

    def compressibility(self, since: Optional[Snapshot] = None) -> float:
        """Z = pA/(n T) from the collision virial, time-averaged since `since` (box only)."""
        s0, s1 = since or self._start, self.snapshot()
        dk = s1.accumulators["kinetic_integral"] - s0.accumulators["kinetic_integral"]
        dw = s1.accumulators["virial"] - s0.accumulators["virial"]
        return 1.0 + dw / (2.0 * dk) if dk > 0 else float("nan")

    def collision_rate(self, since: Optional[Snapshot] = None) -> float:
        """Pair collisions each disk undergoes per unit time: 2 x pair collisions / n / time."""
        s0, s1 = since or self._start, self.snapshot()
        dt = s1.time - s0.time
        return 2.0 * (s1.counters["pair"] - s0.counters["pair"]) / self.n_disks / dt if dt > 0 else float("nan")

    def energy_drift(self, since: Optional[Snapshot] = None) -> float:
        """Relative error of the energy balance: (E_now + lost - gained - E_then) / E_then."""
        s0, s1 = since or self._start, self.snapshot()
        a0, a1 = s0.accumulators, s1.accumulators
        lost = (a1["energy_lost_pairs"] - a0["energy_lost_pairs"]) + (a1["energy_lost_floor"] - a0["energy_lost_floor"])
        gained = a1["energy_in_floor"] - a0["energy_in_floor"]
        return (s1.energy + lost - gained - s0.energy) / abs(s0.energy)

    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit (valid at a synchronisation point, i.e. after
        any run()): engine arrays and counters, the config and the seed. The engine uses no random
        numbers after the initial state, so there is no generator state to carry."""
        s = self._engine.get_state()
        s["config"] = self.config.model_dump(mode="json")
        s["seed"] = self.config.run.seed
        return s

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a get_state() of a simulation with the same config."""
        if state.get("config") is not None and state["config"] != self.config.model_dump(mode="json"):
            raise ValueError("state: it was taken from a simulation with a different config")
        self._engine.set_state({k: v for k, v in state.items() if k not in ("config", "seed")})

    # ------------------------------------------------------------------ summaries
    def summary(self, cpu_seconds: Optional[float] = None) -> dict[str, Any]:
        """The summary object of DESIGN.md for this run's measurement window."""
        samples = getattr(self, "_samples", None) or [self._start, self.snapshot()]
        s0, s1 = samples[0], samples[-1]
        c0, c1 = s0.counters, s1.counters
        out: dict[str, Any] = {"system": self.config.system.kind, "n_disks": self.n_disks, "time": self.time}
        out["collisions"] = c1["pair"] - c0["pair"]
        out["events"] = c1["events"] - c0["events"]
        out["events_by_kind"] = {k: c1[k] - c0[k] for k in ("pair", "floor", "lid", "cross", "check")}
        out["energy_drift"] = self.energy_drift(self._start)
        if self.config.system.kind == "box":
            out["phi"] = self.config.system.phi
            out["Z"] = self.compressibility(s0)
            out["Z_err"] = _block_error(samples, _z_of)
            out["collision_rate"] = self.collision_rate(s0)
            out["T"] = self.temperature()
        else:
            out.update(self._bed_summary())
        if cpu_seconds is not None:
            out["cpu_seconds"] = cpu_seconds
        return out

    def _bed_summary(self) -> dict[str, Any]:
        acc = getattr(self, "_accumulator", None)
        if acc is None or acc.n_measured < 2:
            return {}
        return acc.summary()


def _z_of(a: Snapshot, b: Snapshot) -> float:
    dk = b.accumulators["kinetic_integral"] - a.accumulators["kinetic_integral"]
    return 1.0 + (b.accumulators["virial"] - a.accumulators["virial"]) / (2.0 * dk) if dk > 0 else float("nan")


def _block_error(samples: list[Snapshot], f: Callable[[Snapshot, Snapshot], float], blocks: int = 10) -> float:
    """Standard error of a window observable from `blocks` consecutive sub-windows."""
    if len(samples) < blocks + 1:
        blocks = len(samples) - 1
    if blocks < 2:
        return float("nan")
    idx = np.linspace(0, len(samples) - 1, blocks + 1).round().astype(int)
    vals = np.array([f(samples[i], samples[j]) for i, j in zip(idx[:-1], idx[1:])])
    return float(vals.std(ddof=1) / math.sqrt(blocks))
