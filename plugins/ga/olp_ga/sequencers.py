"""The sequencers olp-ga registers (light module: numpy & co. load inside ``run``).

- ``ga``: the GA sequencer. ``mode: default`` (memetic GA + exact solver, the best
  tour we can find, certified where the exact solver is fast) or ``mode: paper``
  (the seed papers' PMX GA, seed 2's settings).
- ``sa``: seed 2's simulated-annealing baseline.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from olp_core.stages import Options, Sequencer

Metric = Literal["euclidean", "l1", "l2", "max", "time"]


class CommonOptions(Options):
    """Options shared by the sequencers (lengths mm, angles degrees)."""

    metric: Metric = "euclidean"
    path: Literal["open", "closed"] = "open"
    home_mm: tuple[float, float, float] | None = Field(
        default=None, description="fixed start (and end, when closed) position in {W}, mm; euclidean only")
    region_lambda: float = Field(default=0.0, ge=0, description="λ of seed 2 eq. 6")
    regions: dict[str, float] = Field(default_factory=dict, description="μ per seam id (eq. 6); default 0")
    balance: bool = Field(default=True, description="balance weld length between gantry robots (seed 1 §5.1)")
    transfer_mm: float = Field(default=1000.0, ge=0,
                               description="how far beyond its zone a robot may take seams, mm")
    compare_single_robot: bool = Field(default=True, description="also solve all seams with one robot (Fig. 18)")
    pictures: bool = True


class GaSequencer(Sequencer):
    """Orders seams per robot with a GA: memetic + exact by default, or the papers' PMX GA."""

    name = "ga"

    class Options(CommonOptions):
        mode: Literal["default", "paper"] = "default"
        population: int = Field(default=500, ge=2, description="paper mode (seed 2: 500)")
        crossover_rate: float = Field(default=0.8, ge=0, le=1, description="paper mode (seed 2: 0.8)")
        mutation_rate: float = Field(default=0.2, ge=0, le=1, description="paper mode (seed 2: 0.2)")
        generations: int = Field(default=200, ge=1, description="paper mode: at most this many generations")
        repeat: int = Field(default=50, ge=1, description="paper mode: stop when the best repeats this often")
        bias: float = Field(default=1.5, ge=1, le=2, description="rank-selection bias, eq. 15")
        exact_max_nodes: int = Field(default=60, ge=0, description="certify optimality up to this many nodes")
        exact_time_s: float = Field(default=30.0, gt=0)

    def run(self, inputs, ctx):
        from olp_ga.pipeline import run_sequencer

        return run_sequencer(self.name, self.options, inputs.seams, ctx)

    def report_sections(self, artifact):
        from olp_ga.report import sequence_sections

        return sequence_sections(artifact)


class SaSequencer(Sequencer):
    """Orders seams per robot by seed 2's simulated annealing (T 6000, L 4000, α 0.97)."""

    name = "sa"

    class Options(CommonOptions):
        temperature: float = Field(default=6000.0, gt=0)
        chain_length: int = Field(default=4000, ge=1)
        alpha: float = Field(default=0.97, gt=0, lt=1)
        repeat: int = Field(default=30, ge=1)
        max_chains: int = Field(default=400, ge=1)

    def run(self, inputs, ctx):
        from olp_ga.pipeline import run_sequencer

        return run_sequencer(self.name, self.options, inputs.seams, ctx)

    def report_sections(self, artifact):
        from olp_ga.report import sequence_sections

        return sequence_sections(artifact)


SEQUENCERS: dict[str, type[Sequencer]] = {"ga": GaSequencer, "sa": SaSequencer}
