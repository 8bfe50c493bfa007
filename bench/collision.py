"""Collision query cost and the collision sweep's time on fr65 (not a test).

Part 1, per query, on fr65's teaching points (every seam's approach, points and retreat,
solved with the robot of its zone): python-fcl (collide with the torch-tip allowance and
self-collision, the distance of every geometry to the plates, one geometry against one
near plate), coal (the same geometry–plate distance), and the compiled lower bounds of
``olp_core.collision.bounds`` (one geometry against all plates, the whole robot: pose plus
every geometry–plate and self pair, and the same batched over all teaching points in one
compiled loop), and the public queries of ``olp_core.simulate`` (``clearance_issues_at``
per configuration and ``path_clearance`` per sample, contacts only and with the default
clearances per body).

Part 2 (unless ``--no-sweep``): the check stage of ``jobs/fr65.yaml`` run once (read,
classify, sequence, plan, check into a temporary folder, the default clearances) with
the sweep timed per robot, then the same trajectories swept contacts only
(``clearance_mm: 0``); with ``--reference`` the reference sweep
(``olp_core.check.sweep_fcl``, fcl at every tested sample, contacts only) is timed on
them and the reported intervals compared.

Usage: python bench/collision.py [--no-sweep] [--reference]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def fr65_context(tmp: Path):
    """fr65's StageContext after read and classify (block, seams, cell)."""
    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.plugins import load_plugins

    job = load_job(ROOT / "jobs" / "fr65.yaml")
    plugins = load_plugins()
    ctx = StageContext(cell=job.job.cell, out_dir=tmp, job_dir=(ROOT / "jobs"), plugins=plugins, job_name="fr65")
    stages = {s.stage: s for s in job.job.stages}
    read = stages["read"]
    reader_cls = plugins.registry.get("cad_reader", read.use).impl
    reader = reader_cls(reader_cls.Options(**(read.options or {})))
    block = reader.read(ctx.resolve(read.input), ctx)
    cls_ = plugins.registry.get("geometry_classifier", stages["classify"].use).impl
    from olp_core.stages import ClassifyInputs

    seams = cls_(cls_.Options()).run(ClassifyInputs(block), ctx)
    return ctx, block, seams


def teaching_configs(ctx, seams) -> list[tuple[str, np.ndarray, bool]]:
    """(robot, joint values deg/mm, at the seam) of every solvable teaching point."""
    from olp_core.errors import UnreachableError
    from olp_core.geometry.rotations import pose_from_xyzwpr
    from olp_core.kinematics.solver import RobotSolver

    mounts = {m.name: m for m in ctx.cell.robots}
    solvers = {n: RobotSolver(ctx.robot_model(m.model), m, ctx.cell) for n, m in mounts.items()}
    out = []
    for s in seams.seams:
        x = s.points[0].position[0]
        robot = next((n for n, m in mounts.items() if m.zone and m.zone.contains(x)), next(iter(mounts)))
        for tp in [s.approach, *s.points, s.retreat]:
            try:
                q = solvers[robot].solve(pose_from_xyzwpr([*tp.position, *tp.rpy_deg])).best
            except UnreachableError:
                continue
            out.append((robot, np.asarray(q, float), tp.role in ("start", "mid", "end", "via")))
    return out


def _per_call(fn, items, repeats: int = 3) -> float:
    """Best time per item (µs) of ``fn(item)`` over ``repeats`` passes."""
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        for it in items:
            fn(it)
        best = min(best, time.perf_counter() - t)
    return 1e6 * best / max(1, len(items))


def _batched_kernel():
    from numba import njit

    from olp_core.collision.bounds import geometry_plates, pair_bound
    from olp_core.collision.chain import _poses

    @njit(cache=False)
    def batch(values, ch, kinds, params, radii, boxes, pi, pj, out):
        poses = np.empty((kinds.shape[0], 4, 4))
        for k in range(values.shape[0]):
            _poses(values[k], ch[0], ch[1], ch[2], ch[3], ch[4], ch[5], ch[6], ch[7], ch[8], ch[9], poses)
            best = np.inf
            for g in range(kinds.shape[0]):
                d = geometry_plates(poses[g], kinds[g], params[g], boxes[0], boxes[1], boxes[2], boxes[3], boxes[4],
                                    boxes[5], boxes[6], boxes[7], boxes[8], 0.05)
                best = min(best, d)
            for n in range(pi.shape[0]):
                i, j = pi[n], pj[n]
                best = min(best, pair_bound(poses[i], kinds[i], params[i], radii[i], poses[j], kinds[j], params[j],
                                            radii[j], 0.05))
            out[k] = best

    return batch


def query_table(ctx, block, seams) -> None:
    """Part 1: cost per query on fr65's teaching points."""
    import coal
    import fcl

    from olp_core.check.sweep import REFINE_M, _chain_arrays, _Robot, _self_pairs
    from olp_core.collision.bounds import geometry_plates, pair_bounds, plate_bounds
    from olp_core.collision.shapes import fcl_transform
    from olp_core.collision.world import CollisionWorld

    t0 = time.perf_counter()
    world = CollisionWorld.for_cell(block, ctx.cell, ctx.robot_model)
    t_world = time.perf_counter() - t0
    configs = teaching_configs(ctx, seams)
    r1 = [q for r, q, _ in configs if r == "R1"]
    rob = _Robot(world, "R1", world.robot("R1").joint_names)
    rg = rob.rg
    boxes = world.plate_boxes
    t0 = time.perf_counter()
    _ = type(boxes)([m for m in world._plate_meshes_m])
    t_boxes = time.perf_counter() - t0
    pairs = _self_pairs(world, "R1")
    pi = np.array([p[0] for p in pairs], np.int64)
    pj = np.array([p[1] for p in pairs], np.int64)
    torch = rg.labels.index("R1/torch_nozzle")
    print(f"fr65: {len(world.plate_names)} plates ({len(boxes.tri_lo)} triangles), {len(configs)} solved teaching "
          f"points ({len(r1)} of R1); world {t_world:.2f} s, plate boxes {1000 * t_boxes:.1f} ms")

    # the plate nearest the nozzle at each R1 point, posed once (fcl and coal objects)
    near = []
    for q in r1:
        world.place("R1", q)
        best = (np.inf, 0)
        for p, plate in enumerate(world._plates):
            d = fcl.distance(rg.objects[torch], plate, fcl.DistanceRequest(), fcl.DistanceResult())
            best = min(best, (d, p))
        near.append((q, best[1]))
    coal_plates = []
    for v, f in world._plate_meshes_m:
        m = coal.BVHModelOBBRSS()
        m.beginModel(len(f), len(v))
        m.addVertices(np.asarray(v, float))
        m.addTriangles(np.asarray(f, np.int32))
        m.endModel()
        coal_plates.append(m)
    go = rg.inst.collision_model.geometryObjects[torch]
    nozzle_coal = go.geometry

    def fcl_pair(item):
        q, p = item
        fcl.distance(rg.objects[torch], world._plates[p], fcl.DistanceRequest(), fcl.DistanceResult())

    def coal_pair(item, req=coal.DistanceRequest()):
        _, p, tf = item
        coal.distance(nozzle_coal, tf, coal_plates[p], coal.Transform3s(), req, coal.DistanceResult())

    coal_items = []
    for q, p in near:
        world.place("R1", q)
        m = rg.inst.world_from_root @ rg.inst.collision_data.oMg[torch].homogeneous
        coal_items.append((q, p, coal.Transform3s(m[:3, :3], m[:3, 3])))
        rg.objects[torch].setTransform(fcl_transform(m))

    rows = []
    rows.append(("fcl: place the robot (Pinocchio + fcl poses)", _per_call(lambda q: world.place("R1", q), r1)))
    rows.append(("fcl: collide, robot-block + self (issues_at)",
                 _per_call(lambda c: world.issues_at(c[0], c[1], at_seam=c[2]), configs[:400], 1)))
    rows.append(("fcl: distance, every geometry to the plates", _per_call(lambda q: world.clearance("R1", q), r1)))
    # one pair, already posed (pose fixed to the last point: the cost of the query alone)
    rows.append(("fcl: distance, nozzle to its nearest plate", _per_call(fcl_pair, near)))
    rows.append(("coal: distance, nozzle to its nearest plate", _per_call(coal_pair, coal_items)))
    ch = rob.chain
    rows.append(("bound: pose of every geometry (compiled FK)", _per_call(ch.poses, r1)))
    poses = [ch.poses(q) for q in r1]
    args = boxes.arrays
    rows.append(("bound: nozzle to all plates", _per_call(
        lambda p: geometry_plates(p[torch], rob.kinds[torch], rob.params[torch], *args, REFINE_M), poses)))
    out = np.empty((rob.n, len(boxes)))
    objs = np.arange(rob.n, dtype=np.int64)
    rows.append(("bound: every geometry to every plate", _per_call(
        lambda p: plate_bounds(p, rob.kinds, rob.params, objs, *args, REFINE_M, out), poses)))
    pout = np.empty(len(pairs))
    rows.append((f"bound: {len(pairs)} self pairs", _per_call(
        lambda p: pair_bounds(p, rob.kinds, rob.params, rob.radii, p, rob.kinds, rob.params, rob.radii, pi, pj,
                              REFINE_M, pout), poses)))
    batch = _batched_kernel()
    values = np.ascontiguousarray(np.array(r1))
    res = np.empty(len(values))
    batch(values[:2], _chain_arrays(ch), rob.kinds, rob.params, rob.radii, args, pi, pj, res[:2])  # compile
    t = time.perf_counter()
    batch(values, _chain_arrays(ch), rob.kinds, rob.params, rob.radii, args, pi, pj, res)
    rows.append(("bound: batched, pose + all plates + self pairs", 1e6 * (time.perf_counter() - t) / len(values)))
    # the public queries of olp_core.simulate (bounds + fcl for the near pairs, every body's clearance)
    from olp_core.collision.world import CollisionOptions
    from olp_core.simulate import clearance_issues_at, path_clearance

    world0 = CollisionWorld.for_cell(block, ctx.cell, ctx.robot_model, CollisionOptions(clearance_mm=0))
    seam_r1 = [at for r, _, at in configs if r == "R1"]
    for w, tag in ((world0, "contacts only"), (world, "default clearances")):
        clearance_issues_at(w, "R1", r1[0], tip_may_touch=True)  # compile, prepare
        rows.append((f"simulate.clearance_issues_at, {tag}", _per_call(
            lambda c, _w=w: clearance_issues_at(_w, "R1", c[0], tip_may_touch=c[1]), list(zip(r1, seam_r1)))))
        path = np.array(r1)
        t = time.perf_counter()
        found = path_clearance(w, "R1", path, np.array(seam_r1))
        rows.append((f"simulate.path_clearance per sample, {tag} ({len(found)} ranges)",
                     1e6 * (time.perf_counter() - t) / len(path)))
    print(f"\n{'query (R1, fr65 teaching points)':<62}{'us/query':>10}{'queries/s':>12}")
    for name, us in rows:
        print(f"{name:<62}{us:>10.1f}{1e6 / us:>12.0f}")


def sweep_table(reference: bool) -> None:
    """Part 2: the check stage of fr65 with the sweep timed per robot."""
    import olp_core.check.sweep as sweep
    from olp_core.cli import main as olp

    times: dict[str, dict] = {}
    captured: dict = {}
    orig, orig_rr = sweep.sweep_issues, sweep.robot_robot_sweep_issues

    def timed(world, traj, labels, contact_lines, **kw):
        t, c = time.perf_counter(), time.process_time()
        out = orig(world, traj, labels, contact_lines, **kw)
        times[traj.robot] = {"s": time.perf_counter() - t, "cpu": time.process_time() - c, "issues": len(out),
                             **(kw.get("stats") or {})}
        captured[traj.robot] = (world, traj, labels, contact_lines, kw, out)
        return out

    def timed_rr(world, trajectories, labels, **kw):
        t, c = time.perf_counter(), time.process_time()
        out = orig_rr(world, trajectories, labels, **kw)
        times["robot-robot"] = {"s": time.perf_counter() - t, "cpu": time.process_time() - c,
                                "issues": sum(map(len, out.values())), **(kw.get("stats") or {})}
        captured["robot-robot"] = (world, trajectories, labels, kw, out)
        return out

    sweep.sweep_issues, sweep.robot_robot_sweep_issues = timed, timed_rr
    job = (ROOT / "jobs" / "fr65.yaml").read_text()
    job = job.replace("../data/", f"{ROOT}/data/")
    job = job[:job.index("  - stage: write")]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fr65_check.yaml"
        path.write_text(job)
        t = time.perf_counter()
        try:
            olp(["run", str(path), "--out", str(Path(tmp) / "out")])
        except SystemExit as exc:
            if exc.code:
                raise
        total = time.perf_counter() - t
    sweep.sweep_issues, sweep.robot_robot_sweep_issues = orig, orig_rr
    print(f"\nfr65 check stage run (read .. check, default clearances): {total:.1f} s wall; the sweep per robot "
          "(s: wall, cpu: process time):")
    _sweep_rows(times, {})
    # the same trajectories again, contacts only (every clearance 0), against the reference
    from olp_core.collision.clearance import Clearances

    contact: dict[str, dict] = {}
    ref_times: dict[str, tuple[float, bool]] = {}
    for item in captured.values():
        world = item[0]
        world.options = world.options.model_copy(update={"clearance_mm": Clearances.contact_only()})
        for rg in world._robots.values():
            rg.clearances_m = None
    for name, (world, traj, labels, contact_lines, kw, _) in sorted(
            (k, v) for k, v in captured.items() if k != "robot-robot"):
        st: dict = {}
        t, c = time.perf_counter(), time.process_time()
        out = orig(world, traj, labels, contact_lines, tcp_poses=kw.get("tcp_poses"),
                   margin_mm=kw.get("margin_mm", 1.0), stats=st)
        contact[name] = {"s": time.perf_counter() - t, "cpu": time.process_time() - c, "issues": len(out), **st}
        if reference:
            from olp_core.check import sweep_fcl

            t = time.process_time()
            ref = sweep_fcl.sweep_issues(world, traj, labels, contact_lines, tcp_poses=kw.get("tcp_poses"),
                                         margin_mm=kw.get("margin_mm", 1.0))
            ref_times[name] = (time.process_time() - t, [i.model_dump() for i in ref] == [i.model_dump() for i in out])
    if "robot-robot" in captured:
        world, trajectories, labels, kw, _ = captured["robot-robot"]
        st = {}
        t, c = time.perf_counter(), time.process_time()
        out = orig_rr(world, trajectories, labels, margin_mm=kw.get("margin_mm", 1.0), stats=st)
        contact["robot-robot"] = {"s": time.perf_counter() - t, "cpu": time.process_time() - c,
                                  "issues": sum(map(len, out.values())), **st}
        if reference:
            from olp_core.check import sweep_fcl

            t = time.process_time()
            ref = sweep_fcl.robot_robot_sweep_issues(world, trajectories, labels, margin_mm=kw.get("margin_mm", 1.0))
            same = {k: [i.model_dump() for i in v] for k, v in ref.items()} == \
                {k: [i.model_dump() for i in v] for k, v in out.items()}
            ref_times["robot-robot"] = (time.process_time() - t, same)
    print("\nthe same trajectories, contacts only (clearance_mm: 0)" +
          ("; ref: the reference sweep's process time, same: identical issues" if reference else "") + ":")
    _sweep_rows(contact, ref_times)


def _sweep_rows(times: dict[str, dict], ref_times: dict[str, tuple[float, bool]]) -> None:
    head = (f"{'robot':<12}{'samples':>9}{'tested':>8}{'contact':>8}{'fcl dist':>9}{'fcl coll':>9}{'issues':>7}"
            f"{'s':>7}{'cpu':>7}")
    print(head + (f"{'ref cpu':>8}{'same':>6}" if ref_times else ""))
    for name, st in times.items():
        samples = st.get("samples", st.get("steps", 0))
        tested = st.get("tested", st.get("robot_robot_tested", 0))
        row = (f"{name:<12}{samples:>9}{tested:>8}{st.get('in_contact', 0):>8}{st.get('fcl_distance', 0):>9}"
               f"{st.get('fcl_collide', 0):>9}{st['issues']:>7}{st['s']:>7.2f}{st['cpu']:>7.2f}")
        if name in ref_times:
            row += f"{ref_times[name][0]:>8.2f}{'yes' if ref_times[name][1] else 'NO':>6}"
        print(row)
    print(f"{'total':<12}{'':>9}{'':>8}{'':>8}{'':>9}{'':>9}{'':>7}{sum(s['s'] for s in times.values()):>7.2f}"
          f"{sum(s['cpu'] for s in times.values()):>7.2f}"
          + (f"{sum(v[0] for v in ref_times.values()):>8.2f}" if ref_times else ""))


def main() -> None:
    args = sys.argv[1:]
    with tempfile.TemporaryDirectory() as tmp:
        query_table(*fr65_context(Path(tmp)))
    if "--no-sweep" not in args:
        sweep_table("--reference" in args)


if __name__ == "__main__":
    main()
