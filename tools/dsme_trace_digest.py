"""Run one robot's written DSME job program through the controller's interpreter as the
``link`` stage does, and print digests of what it produced: the proof that a change to the
emulator (or to the core it uses) leaves its traces byte-identical.

    .venv/bin/python tools/dsme_trace_digest.py jobs/fr65.yaml out/fr65 R1 [--collision report] [--instructions 120]

The program is ``<RUN>/dsme/<block>_<ROBOT>.job``, the block ``<RUN>/artifacts/read.json``,
the cell, the injected deviation and the collision mode the job's ``link`` options (unless
``--collision`` overrides the mode). Prints one JSON line: the number of 16 ms samples, the
first 16 hex digits of the SHA-256 of the trace JSON (exactly as ``link/<ROBOT>.trace.json``
is written), of the full-precision joints, of the TCP poses and of the run report, the error
(or null), and, when ``<RUN>/link/<ROBOT>.trace.json`` exists and the whole program ran,
whether the trace equals that file byte for byte. ``--instructions N`` runs only the first N
instructions (a quicker check, e.g. with collisions reported).
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path
from typing import Optional

import typer


def digest(data: bytes) -> str:
    """The first 16 hex digits of the SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()[:16]


def main(job_file: Path, run_dir: Path, robot: str,
         collision: Optional[str] = typer.Option(None, help="stop, report or off (default: the job's link option)"),
         instructions: Optional[int] = typer.Option(None, min=1, help="run only the first N instructions")) -> None:
    from olp_core.domain import Block
    from olp_core.jobs import load_job
    from olp_core.motion.trajectory import Trajectory
    from olp_dsme_controller.interpreter import ProgramRuntimeError, RobotController
    from olp_dsme_controller.program import read_job_program, standard_program_texts
    from olp_dsme_controller.robot_models import dsme_robot_model
    from olp_dsme_controller.touch import Deviation, block_json, block_world_from_json

    job = load_job(job_file).job
    link = next((s.options for s in job.stages if s.stage == "link"), {})
    mount = job.cell.robot(robot)
    block = Block.model_validate_json((run_dir / "artifacts" / "read.json").read_bytes())
    dev = Deviation(*link["deviation"]) if link.get("deviation") else None
    world = block_world_from_json(block_json(block, job.cell.placement, dev))
    (job_path,) = sorted((run_dir / "dsme").glob(f"*_{robot}.job"))
    texts = standard_program_texts(read_job_program(job_path).standard)
    if instructions:
        texts["pgm"] = "\n".join(texts["pgm"].split("\n")[:1 + instructions]) + "\n"
    ctl = RobotController(mount.name, dsme_robot_model(mount.model), mount, job.cell.gantry,
                          collision=collision or link.get("collision", "report"))
    program = ctl.program_from_parts(job_path.stem, {k: v.encode("utf-8") for k, v in texts.items()})
    t0 = time.perf_counter()
    ex = ctl.execute(program, world=world)
    samples, error = [], None
    try:
        for s in ex:
            samples.append(s)
    except ProgramRuntimeError as exc:
        error = {"code": exc.code, "message": exc.message, "line": exc.line, "file": exc.file}
    trace = Trajectory(robot=robot, model=ctl.model_name, dt_s=ctl.dt_s, joint_names=list(ctl.joint_names),
                       positions=[[round(v, 6) for v in s.joints] for s in samples],
                       arc_on=[bool(s.arc_on) for s in samples], line=[int(s.line) for s in samples]
                       ).model_dump_json().encode("utf-8")
    out = {"samples": len(samples), "trace": digest(trace),
           "joints": digest(repr([s.joints for s in samples]).encode()),
           "tcp": digest(repr([s.tcp for s in samples]).encode()),
           "report": digest(json.dumps(ex.report(), sort_keys=True).encode()), "error": error,
           "collisions": len(ex.collisions), "run_s": round(time.perf_counter() - t0, 1)}
    ref = run_dir / "link" / f"{robot}.trace.json"
    if not instructions and ref.exists():
        out["equal_to_link_trace"] = ref.read_bytes() == trace
    print(json.dumps(out))


if __name__ == "__main__":
    typer.run(main)
