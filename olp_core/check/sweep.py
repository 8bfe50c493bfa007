"""Collision checks that cover every sample of a trajectory: conservative advancement on
cheap lower bounds, python-fcl only where a bound cannot clear a pair.

Every 16 ms sample of a program is either **tested** or **proven free**. At a tested
sample each robot geometry's clearance to the plates (and each checked self-collision
pair's clearance) is bounded from below by :mod:`olp_core.collision.bounds` (compiled,
about a microsecond per geometry); only when that bound is at or below the margin does
python-fcl measure the exact distance of that geometry to the plates the bound did not
clear. A clearance d (bound or exact) proves the following samples free while no point of
the geometry can have moved d − margin:

- **tool** (geometries fixed to the last arm joint: link 6, flange, torch): where the TCP
  pose of every sample is known (the Cartesian moves), a point at distance ρ from the TCP
  moves at most ``|Δp_tcp| + Δθ·ρ``; elsewhere the joint bound below.
- **everything else** (and the tool during joint moves): joint j turning by Δq_j moves a
  point of geometry g by at most ``R_gj·|Δq_j|`` (prismatic: ``|Δq_j|``), ``R_gj`` the
  sum of the joint offsets from j down to g's joint plus g's bounding radius.
- **self pairs**: the joints between the two geometries, both geometries' radii.

Each geometry and each self pair keeps the sample up to which it is proven free; the next
tested sample is the first one where some proof runs out (or where the torch-tip rule
changes). The torch **tip** is left out on the lines where it is meant to touch
(:data:`~olp_core.check.program_motion.CONTACT_KINDS`).

A sample is **in contact** when some geometry's fcl distance to the plates, or some
self pair's, is at most the margin. There the touching pairs are listed (fcl collide on
the pairs whose bound does not clear them), and the sweep steps ``contact_stride``
samples at a time (and to the first sample of each program line) while contact lasts.
The tested samples in contact, and so the reported intervals, are the same as those of
the reference implementation that measures every geometry with fcl at every tested
sample (:mod:`olp_core.check.sweep_fcl`): the bounds only decide where fcl must look.

Robot–robot contacts (robots started together at t = 0) use the same advancement on the
bound between the two robots' geometries, fcl for the pairs it cannot clear.

Reports: one :class:`~olp_core.stages.PointIssue` per touching pair and contiguous run of
tested samples on one program line (as :mod:`olp_core.collision.along` does).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from olp_core.collision.along import _Runs
from olp_core.collision.world import Contact, CollisionWorld, _unique
from olp_core.errors import RobotModelError
from olp_core.stages import PointIssue

BAND_M = 2e-5
"""Safety band (m) between a bound and the margin: a bound clears a pair only when it
exceeds the margin by this much (far above the bounds' rounding, ~1e-15 m, and fcl's)."""

REFINE_M = 0.05
"""Plates whose box lies within this distance (m) of a geometry are bounded triangle by
triangle."""


@dataclass
class _Groups:
    """One robot's geometries split for the sweep and their motion bounds."""

    tool: list[int]
    arm: list[int]
    tip: int | None
    r_arm: np.ndarray  # (n,) max over the arm group of R_gj (m per rad, or 1 for prismatic)
    r_tool: np.ndarray  # (n,) the same over the tool group (tip included)
    rho_tool: float  # m, farthest tool point from the TCP
    rad: np.ndarray  # (n,) factor from trajectory units (deg, mm) to rad, m


def _geometry_radius(go) -> tuple[np.ndarray, float]:
    """Centre (in its joint frame, m) and radius (m) of a geometry's bounding sphere."""
    g = go.geometry
    g.computeLocalAABB()
    c = go.placement.translation + go.placement.rotation @ np.asarray(g.aabb_center, float)
    return np.asarray(c, float), float(g.aabb_radius)


def _groups(world: CollisionWorld, robot: str, joint_names: list[str]) -> _Groups:
    """The tool / arm split of ``robot``'s geometries and their per-joint motion radii."""
    rg = world._robots[robot]
    inst = rg.inst
    pm = inst.pin_model
    cm = inst.collision_model
    names = list(joint_names)
    jid = [pm.getJointId(n) for n in names]
    kind = [inst._q_index[n][2] for n in names]
    last = max(jid)  # the last actuated joint carries the tool
    fl = pm.frames[inst.flange_frame]
    tcp_in_joint = fl.placement.homogeneous @ inst.tcp_in_flange
    r_arm = np.zeros(len(names))
    r_tool = np.zeros(len(names))
    rho = 0.0
    tool, arm = [], []
    for i, go in enumerate(cm.geometryObjects):
        centre, radius = _geometry_radius(go)
        j = int(go.parentJoint)
        is_tool = j == last and j != 0
        (tool if is_tool else arm).append(i)
        if is_tool:
            rho = max(rho, float(np.linalg.norm(centre - tcp_in_joint[:3, 3])) + radius)
        # R_gj along the chain from g's joint up to the root
        reach = float(np.linalg.norm(centre)) + radius
        k = j
        while k > 0:
            if k in jid:
                col = jid.index(k)
                val = 1.0 if kind[col] == "prismatic" else reach
                if is_tool:
                    r_tool[col] = max(r_tool[col], val)
                else:
                    r_arm[col] = max(r_arm[col], val)
            reach += float(np.linalg.norm(pm.jointPlacements[k].translation))
            k = pm.parents[k]
    rad = np.array([1e-3 if kd == "prismatic" else np.pi / 180.0 for kd in kind])
    tip = rg.tip
    return _Groups([i for i in tool if i != tip], arm, tip, r_arm, np.maximum(r_tool, 0.0), rho, rad)


def _rotation_angles(r: np.ndarray) -> np.ndarray:
    """Rotation angles (rad) between consecutive rotation matrices (K, 3, 3) → (K-1,):
    ``2·asin(‖R₁ - R₀‖_F / 2√2)``, accurate for the small turns between samples."""
    diff = np.diff(r, axis=0)
    norm = np.sqrt(np.einsum("kij,kij->k", diff, diff))
    return 2.0 * np.arcsin(np.minimum(1.0, norm / (2.0 * np.sqrt(2.0))))


def motion_bounds(groups: _Groups, positions: np.ndarray, tcp_poses: np.ndarray | None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative motion bounds (K,) in m of the arm group and of the tool group along
    ``positions`` (K, n) (deg/mm); ``tcp_poses`` (K, 4, 4) mm with NaN rows where unknown."""
    dq = np.abs(np.diff(positions, axis=0)) * groups.rad  # (K-1, n) rad / m
    arm = dq @ groups.r_arm
    tool = dq @ groups.r_tool
    if tcp_poses is not None and len(positions) > 1:
        t = np.asarray(tcp_poses, float)
        known = np.isfinite(t[:, 0, 0])
        both = known[:-1] & known[1:]
        if both.any():
            dp = np.linalg.norm(np.diff(np.nan_to_num(t[:, :3, 3]), axis=0), axis=1) / 1000.0
            ang = _rotation_angles(np.nan_to_num(t[:, :3, :3]))
            rigid = dp + ang * groups.rho_tool
            tool = np.where(both, np.minimum(rigid, tool), tool)
    z = np.zeros(1)
    return np.concatenate([z, np.cumsum(arm)]), np.concatenate([z, np.cumsum(tool)])


def _label(traj, k: int, labels: Mapping[int, tuple]) -> tuple[str | None, str | None, int | None]:
    line = int(traj.line[k]) if k < len(traj.line) else None
    if line is None:
        return None, f"sample {k}", None
    seam, motion = labels.get(line, (None, f"line {line}"))
    return seam, motion, line


def _self_pairs(world: CollisionWorld, robot: str) -> list[tuple[int, int]]:
    """Index pairs of the robot's geometries that self-collision checks (not allowed)."""
    rg = world._robots[robot]
    n = len(rg.objects)
    return [(i, j) for i in range(n) for j in range(i + 1, n) if (i, j) not in rg.allowed]


def _motion_columns(g: _Groups, positions: np.ndarray, cum_arm: np.ndarray, cum_tool: np.ndarray) -> np.ndarray:
    """Cumulative motion bounds (K, n + 2), m: per joint column ``Σ|Δq_j|`` (rad or m)
    along ``positions`` (K, n), then the arm group's and the tool group's bound."""
    k_all, n = positions.shape
    cm = np.zeros((k_all, n + 2))
    if k_all > 1:
        np.cumsum(np.abs(np.diff(positions, axis=0)) * g.rad, axis=0, out=cm[1:, :n])
    cm[:, n] = cum_arm
    cm[:, n + 1] = cum_tool
    return cm


def _self_pair_weights(world: CollisionWorld, robot: str, joint_names: list[str], pairs, g: _Groups) -> np.ndarray:
    """Weights (len(pairs), n + 2) over :func:`_motion_columns` bounding the relative
    motion of each self pair: over the joints between the two geometries (below their
    common ancestor), twice the larger of the arm and tool radii about the joint."""
    rg = world._robots[robot]
    pm = rg.inst.pin_model
    jid = [pm.getJointId(n) for n in joint_names]

    def chain(j: int) -> set[int]:
        out = set()
        while j > 0:
            out.add(j)
            j = pm.parents[j]
        return out

    r = 2.0 * np.maximum(g.r_arm, g.r_tool)
    w = np.zeros((len(pairs), len(jid) + 2))
    for n, (i, j) in enumerate(pairs):
        ci, cj = chain(rg.joints[i]), chain(rg.joints[j])
        between = (ci | cj) - (ci & cj)
        for c, x in enumerate(jid):
            if x in between:
                w[n, c] = r[c]
    return w


class _Robot:
    """One robot's geometry for the sweep: the compiled chain and shape table for the
    bounds, and fcl placement (through Pinocchio, as :meth:`CollisionWorld.place`) for
    the exact queries, posed at most once per sample."""

    def __init__(self, world: CollisionWorld, robot: str, joint_names: list[str]) -> None:
        from olp_core.collision.bounds import bounding_radii, shape_table
        from olp_core.collision.chain import geometry_chain

        self.world = world
        self.rg = world._robots[robot]
        self.names = list(joint_names)
        self.chain = geometry_chain(self.rg.inst, self.names)
        self.kinds, self.params = shape_table(self.rg.inst.collision_model.geometryObjects)
        self.radii = bounding_radii(self.kinds, self.params)
        self.n = len(self.kinds)
        self._k = -1
        self._placed: set[int] = set()
        self.poses_k = -1
        self.poses = np.empty((self.n, 4, 4))
        self.counts = {"fcl_distance": 0, "fcl_collide": 0}

    def pose(self, k: int, values: np.ndarray) -> np.ndarray:
        """The geometries' poses (G, 4, 4) at sample k (compiled FK, cached per sample)."""
        if self.poses_k != k:
            self.poses = self.chain.poses(values)
            self.poses_k = k
        return self.poses

    def place(self, k: int, values: np.ndarray, idx) -> None:
        """Give the fcl objects ``idx`` their poses at sample ``k`` (Pinocchio, as the world does)."""
        from olp_core.collision.shapes import fcl_transform

        inst = self.rg.inst
        if self._k != k:
            inst.update_collision_placements(inst.q_from_values(values, self.names))
            self._k = k
            self._placed = set()
        w = inst.world_from_root
        oMg = inst.collision_data.oMg
        for i in idx:
            if i not in self._placed:
                self.rg.objects[i].setTransform(fcl_transform(w @ oMg[i].homogeneous))
                self._placed.add(i)
        self.rg.placed_q = None


def _fcl_distance(a, b) -> float:
    import fcl

    return float(fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult()))


def _fcl_collide(a, b) -> bool:
    import fcl

    res = fcl.CollisionResult()
    return bool(fcl.collide(a, b, fcl.CollisionRequest(), res)) and bool(res.contacts)


def _plate_rows(world: CollisionWorld, rob: _Robot, k: int, values: np.ndarray, objs: list[int],
                refine_m: float) -> np.ndarray:
    """Lower bounds (len(objs), P), m, of the distances of geometries ``objs`` to each plate
    at sample k; plates farther than ``refine_m`` keep their box distance."""
    from olp_core.collision.bounds import plate_bounds

    out = np.empty((len(objs), len(world._plates)))
    plate_bounds(rob.pose(k, values), rob.kinds, rob.params, np.asarray(objs, np.int64), *world.plate_boxes.arrays,
                 refine_m, out)
    return out


def _pair_bounds(a: _Robot, pa: np.ndarray, b: _Robot, pb: np.ndarray, pi: np.ndarray, pj: np.ndarray,
                 refine_m: float = REFINE_M) -> np.ndarray:
    from olp_core.collision.bounds import pair_bounds

    out = np.empty(len(pi))
    pair_bounds(pa, a.kinds, a.params, a.radii, pb, b.kinds, b.params, b.radii, pi, pj, refine_m, out)
    return out


def sweep_issues(world: CollisionWorld, traj, labels: Mapping[int, tuple], contact_lines: set[int], *,
                 tcp_poses: np.ndarray | None = None, margin_mm: float = 1.0, contact_stride: int = 8,
                 stats: dict | None = None, records: list | None = None, stop_at_first: bool = False
                 ) -> list[PointIssue]:
    """Robot–block and self-collisions of one robot along every sample of ``traj``
    (``stop_at_first``: stop at the first sample in violation and report only what it
    found there, for a caller that only needs to know whether the path is free).

    Parameters
    ----------
    world : CollisionWorld holding robot ``traj.robot`` and the plates.
    traj : SampledTrajectory (positions (K, n) URDF deg/mm every ``dt_s``; ``line``).
    labels : line → (seam id, motion label) for the report.
    contact_lines : lines where the torch tip may touch (it is left out there).
    tcp_poses : optional (K, 4, 4) TCP poses in mm (NaN rows where unknown) for the
        tool bound; without it the joint bound is used throughout.
    margin_mm : clearance kept in reserve, mm.
    contact_stride : inside a run of contacts (where no clearance proves anything) every
        this-many-th sample is tested, and always the first of each program line: a
        reported run's span is exact to that many samples.
    stats : filled with the numbers of samples, tested samples, samples in contact, and
        the fcl distance and collide queries made.
    records : if given, extended with each reported run as ``(k0, k1, kind, a, b, line,
        distance_mm or None, required_mm)`` (see :class:`~olp_core.collision.along._Runs`).

    Returns
    -------
    list of PointIssue
        One per touching pair and run of tested samples on one line, in time order.
    """
    from olp_core.check.sweep_skip import skip_robot

    robot = traj.robot
    names = list(traj.joint_names)
    try:
        g, rob, pairs, pair_w = _prepared(world, robot, names)
    except (RobotModelError, ValueError) as exc:  # a joint or shape the bounds do not cover: fcl throughout
        from olp_core.check import sweep_fcl

        if records is not None or not world.options.clearance_mm.is_contact_only:
            raise RobotModelError(f"robot {robot}: clearances need the collision bounds: {exc}") from exc
        return sweep_fcl.sweep_issues(world, traj, labels, contact_lines, tcp_poses=tcp_poses, margin_mm=margin_mm,
                                      contact_stride=contact_stride, stats=stats)
    rob._k = rob.poses_k = -1  # poses are per sample of this trajectory
    rob.counts = {"fcl_distance": 0, "fcl_collide": 0}
    rg = rob.rg
    plates = world._plates
    n_plates = len(plates)
    pos = np.ascontiguousarray(traj.positions, float)
    k_all = len(pos)
    n_cols = pos.shape[1]
    cm = _motion_columns(g, pos, *motion_bounds(g, pos, tcp_poses))
    tool_set = set(g.tool) | ({g.tip} if g.tip is not None else set())
    obj_w = np.zeros((rob.n, n_cols + 2))
    for i in range(rob.n):
        obj_w[i, n_cols + 1 if i in tool_set else n_cols] = 1.0
    margin = margin_mm / 1000.0
    clr_run = np.ascontiguousarray(world.geometry_clearances_m(robot), float)
    # during a touch search (lines labelled "touch") the gas nozzle keeps its sensing clearance
    clr_sense = np.ascontiguousarray(world.geometry_clearances_m(robot, sensing=True), float)
    renew = np.nonzero(clr_sense != clr_run)[0]  # the geometries whose proofs end where the rule changes
    clr = clr_run
    refine = max(REFINE_M, margin + BAND_M + float(max(clr_run.max(initial=0.0), clr_sense.max(initial=0.0))) + 0.005)
    runs = _Runs(traj.dt_s)
    line_arr = np.asarray(traj.line, int) if len(traj.line) else np.zeros(k_all, int)
    contact = np.isin(line_arr, np.fromiter(contact_lines, int, len(contact_lines))) if contact_lines else \
        np.zeros(k_all, bool)
    body = [i for i in range(rob.n) if i != g.tip]
    body_arr = np.array(body, np.int64)
    pi = np.array([p[0] for p in pairs], np.int64)
    pj = np.array([p[1] for p in pairs], np.int64)
    due = np.zeros(rob.n, np.int64)  # geometry i proven farther than the margin from the plates before due[i]
    due_pair = np.zeros(len(pairs), np.int64)
    last = np.zeros(rob.n, np.int64)  # where each proof was made
    last_pair = np.zeros(len(pairs), np.int64)
    boxes = world.plate_boxes
    ch = rob.chain
    line_change = np.concatenate([np.nonzero(np.diff(line_arr))[0] + 1, [k_all]]) if k_all else np.zeros(1, int)
    sensing_lines = [ln for ln, lab in labels.items() if len(lab) > 1 and lab[1] == "touch"] if len(renew) else []
    sense = np.isin(line_arr, np.asarray(sensing_lines, int)) if sensing_lines else np.zeros(k_all, bool)
    sense_flips = (np.nonzero(sense[1:] != sense[:-1])[0] + 1).astype(np.int64)
    # where the tip rule or the clearances change: no skip steps over them
    flips = np.union1d(np.nonzero(contact[1:] != contact[:-1])[0] + 1, sense_flips).astype(np.int64)
    tip = -1 if g.tip is None else g.tip
    poses_buf = np.empty((rob.n, 4, 4))
    tested = in_contact = 0
    k = 0
    while k < k_all:
        tested += 1
        if k > 0 and sense[k] != sense[k - 1]:  # proofs made under the other clearances end here
            due[renew] = np.minimum(due[renew], k)
        clr = clr_sense if sense[k] else clr_run
        at_seam = bool(contact[k])
        values = pos[k]
        checked = body if (at_seam or g.tip is None) else body + [g.tip]
        touching, block, near_m = _block_at(world, rob, k, values, [i for i in checked if due[i] <= k], due, last,
                                            cm, obj_w, margin, g.tip, clr) if n_plates else (False, [], {})
        self_touching, selfc = _self_at(rob, k, values, pairs, pi, pj, due_pair, last_pair, cm, pair_w, margin) \
            if pairs else (False, [])
        keys: dict[tuple, tuple[str, str | None, str | None]] = {}
        if touching or self_touching:
            seam, point, line = _label(traj, k, labels)
            contacts = (block if touching else []) + (selfc if self_touching else [])
            for c in contacts:
                if c.accepted or (at_seam and g.tip is not None and c.a == rg.labels[g.tip]):
                    continue
                near = near_m.get((c.a, c.b)) if c.kind == "block" else None
                keys[(c.kind, c.a, c.b, line)] = (f"{c.a} touches {c.b}", seam, point) if near is None else \
                    (f"{c.a} touches {c.b}", seam, point, near)
        runs.step(k, keys)
        if keys and stop_at_first:
            break
        if touching or self_touching:
            in_contact += 1
            # inside a contact run: every contact_stride-th sample, never past the line's end
            end = int(line_change[np.searchsorted(line_change, k, side="right")])
            nk = min(k + contact_stride, end)
            k = nk if nk < k_all else (k_all - 1 if k < k_all - 1 else k_all)
            continue
        # the next sample where some proof runs out
        nxt = k_all
        if n_plates and checked:
            nxt = min(nxt, int(due[checked].min()))
        if pairs:
            nxt = min(nxt, int(due_pair.min()))
        # never step over a change of the tip rule (contact lines)
        c = int(np.searchsorted(flips, k, side="right"))
        if c < len(flips):
            nxt = min(nxt, int(flips[c]))
        if nxt >= k_all and k < k_all - 1:
            nxt = k_all - 1
        k_tested, k = k, max(k + 1, nxt)
        if k < k_all and sense[k] == sense[k_tested]:  # on through the samples the bounds alone prove free
            s = int(np.searchsorted(sense_flips, k, side="right"))
            stop = int(sense_flips[s]) if s < len(sense_flips) else k_all  # clearances change there: test it
            k, n = skip_robot(k, pos[:stop], ch.parent, ch.placement, ch.kind, ch.axis, ch.column, ch.scale, ch.home,
                              ch.world, ch.geom_joint, ch.geom_placement, rob.kinds, rob.params, rob.radii,
                              *boxes.arrays, refine, body_arr,
                              tip, contact, cm, obj_w, due, last, pi, pj, pair_w, due_pair, last_pair, flips, margin,
                              BAND_M, clr, poses_buf)
            tested += n
    if stats is not None:
        stats.update({"samples": int(k_all), "tested": int(tested), "in_contact": int(in_contact), **rob.counts})
    issues = runs.finish()
    if records is not None:
        records.extend(runs.records)
    return issues


def _prepared(world: CollisionWorld, robot: str, names: list[str]):
    """(groups, compiled robot, checked self pairs, their motion weights) of ``robot`` with
    trajectory columns ``names``, built once per world."""
    cache = world.__dict__.setdefault("_sweep_prepared", {})
    key = (robot, tuple(names))
    if key not in cache:
        g = _groups(world, robot, names)
        rob = _Robot(world, robot, names)
        pairs = _self_pairs(world, robot) if world.options.self_collision else []
        cache[key] = (g, rob, pairs, _self_pair_weights(world, robot, names, pairs, g))
    return cache[key]


def _block_at(world: CollisionWorld, rob: _Robot, k: int, values: np.ndarray, unproven: list[int], due, last, cm,
              obj_w, margin: float, tip: int | None, clr: np.ndarray
              ) -> tuple[bool, list[Contact], dict[tuple[str, str], tuple[float, float]]]:
    """Robot–plate test at sample k of the geometries not proven free here.

    ``clr`` (G,) is each geometry's required clearance, m. Returns whether one of them is
    within its clearance plus the margin of a plate (fcl's distance), the pairs that
    violate (as :meth:`CollisionWorld.block_contacts` lists them, geometry then plate
    order, the tip's last; then the clearance violations) and, for the violations of a
    clearance > 0, (a, b) → (distance mm, required mm).

    Geometries without clearance: fcl collide on the pairs whose bound is within the
    band; when one touches, no distance is needed. Geometries with clearance c: fcl
    distance to every plate whose bound is within c plus the margin; a distance below c
    violates. Each geometry's proof (``due``, ``last``) moves on from its bound or its
    fcl distance less its clearance.
    """
    from olp_core.check.sweep_skip import advance

    if not unproven:
        return False, [], {}
    clear = margin + BAND_M
    rows = _plate_rows(world, rob, k, values, unproven, clear + float(clr[unproven].max()))
    rg = rob.rg
    near: list[tuple[int, np.ndarray]] = []
    near_c: list[tuple[int, np.ndarray]] = []
    for i, row in zip(unproven, rows):
        low = float(row.min()) - clr[i]
        if low > clear:
            due[i] = advance(cm, obj_w[i], k, low, margin, BAND_M)
            last[i] = k
        else:
            (near_c if clr[i] > 0.0 else near).append((i, row))
    hits: list[tuple[int, int]] = []
    tip_hits: list[int] = []
    for i, row in near:
        touch = np.nonzero(row <= BAND_M)[0].tolist()
        if touch:
            rob.place(k, values, (i,))
        for p in touch:
            rob.counts["fcl_collide"] += 1
            if _fcl_collide(rg.objects[i], world._plates[p]):
                (tip_hits.append(p) if i == tip else hits.append((i, p)))
    touching = bool(hits or tip_hits)
    for i, row in near:
        if touching:  # decided: the geometries near a plate keep no proof
            due[i] = k + 1
            continue
        d = _exact_plate_distance(rob, k, values, i, row, world._plates, clear)
        if d <= margin:
            touching = True
            due[i] = k + 1
        else:
            due[i] = advance(cm, obj_w[i], k, d, margin, BAND_M)
            last[i] = k
    out = [Contact("block", rg.labels[i], f"plate {world.plate_names[p]}") for i, p in sorted(hits)]
    out += [Contact("block", rg.labels[tip], f"plate {world.plate_names[p]}") for p in sorted(tip_hits)]
    near_m: dict[tuple[str, str], tuple[float, float]] = {}
    for i, row in near_c:
        need = float(clr[i])
        d, violated = _clearance_distances(rob, k, values, i, row, world._plates, need + clear, need)
        if d - need <= margin:
            touching = True
            due[i] = k + 1
        else:
            due[i] = advance(cm, obj_w[i], k, d - need, margin, BAND_M)
            last[i] = k
        for p, dp in violated:
            c = Contact("block", rg.labels[i], f"plate {world.plate_names[p]}")
            out.append(c)
            dm = max(0.0, dp) * 1000.0  # a link may carry several solids: the most violating
            prev = near_m.get((c.a, c.b))
            if prev is None or dm - need * 1000.0 < prev[0] - prev[1]:
                near_m[(c.a, c.b)] = (dm, need * 1000.0)
    if not touching:
        return False, [], {}
    return True, _unique(out), near_m


def _clearance_distances(rob: _Robot, k: int, values: np.ndarray, i: int, row: np.ndarray, plates, within: float,
                         need: float) -> tuple[float, list[tuple[int, float]]]:
    """Geometry i at sample k against the plates whose bound ``row`` is within ``within``
    (m): fcl's distance to each; returns a lower bound (m) of its distance to all plates
    (fcl's where measured) and the (plate, distance m) nearer than ``need`` (m)."""
    rob.place(k, values, (i,))
    obj = rob.rg.objects[i]
    near = row <= within
    d = float(row[~near].min()) if not near.all() else float("inf")
    violated = []
    for p in np.nonzero(near)[0].tolist():
        rob.counts["fcl_distance"] += 1
        dp = _fcl_distance(obj, plates[p])
        d = min(d, dp)
        if dp < need:
            violated.append((p, dp))
    return d, violated


def _exact_plate_distance(rob: _Robot, k: int, values: np.ndarray, i: int, row: np.ndarray, plates,
                          clear: float) -> float:
    """A lower bound (m) of geometry i's distance to the plates at sample k that is fcl's
    distance whenever that is at most the margin: fcl on the plates the bound ``row``
    does not clear (nearest first), the bound for the rest."""
    rob.place(k, values, (i,))
    obj = rob.rg.objects[i]
    near = row <= clear
    d = float(row[~near].min()) if not near.all() else float("inf")
    margin = clear - BAND_M
    idx = np.nonzero(near)[0]
    for p in idx[np.argsort(row[idx], kind="stable")].tolist():
        rob.counts["fcl_distance"] += 1
        d = min(d, _fcl_distance(obj, plates[p]))
        if d <= margin:
            break
    return d


def _self_at(rob: _Robot, k: int, values: np.ndarray, pairs, pi, pj, due, last, cm, pair_w,
             margin: float) -> tuple[bool, list[Contact]]:
    """Self-collision test at sample k of the pairs not proven free here: whether one is
    within the margin (fcl's distance) and, if so, the touching pairs as
    :meth:`CollisionWorld.self_contacts` lists them (pair order), by fcl collide on the
    pairs whose bound is within the band. Proofs move on as in :func:`_block_at`."""
    from olp_core.check.sweep_skip import advance

    open_ = np.nonzero(due <= k)[0]
    if not len(open_):
        return False, []
    pose = rob.pose(k, values)
    low = _pair_bounds(rob, pose, rob, pose, pi[open_], pj[open_])
    clear = margin + BAND_M
    rg = rob.rg
    near = []
    for n, lo in zip(open_.tolist(), low.tolist()):
        if lo > clear:
            due[n] = advance(cm, pair_w[n], k, lo, margin, BAND_M)
            last[n] = k
        else:
            near.append((n, lo))
    found = []
    for n, lo in near:
        if lo <= BAND_M:
            i, j = pairs[n]
            rob.place(k, values, (i, j))
            rob.counts["fcl_collide"] += 1
            if _fcl_collide(rg.objects[i], rg.objects[j]):
                found.append(n)
    touching = bool(found)
    for n, _ in near:
        if touching:
            due[n] = k + 1
            continue
        i, j = pairs[n]
        rob.place(k, values, (i, j))
        rob.counts["fcl_distance"] += 1
        d = _fcl_distance(rg.objects[i], rg.objects[j])
        if d <= margin:
            touching = True
            due[n] = k + 1
        else:
            due[n] = advance(cm, pair_w[n], k, d, margin, BAND_M)
            last[n] = k
    if not touching:
        return False, []
    return True, _unique([Contact("self", rg.labels[pairs[n][0]], rg.labels[pairs[n][1]]) for n in sorted(found)])


def _ancestor_columns(world: CollisionWorld, robot: str, joint_names: list[str], geom: int) -> np.ndarray:
    """Mask (n,) of the trajectory columns whose joints move geometry ``geom``."""
    rg = world._robots[robot]
    pm = rg.inst.pin_model
    up, j = set(), rg.joints[geom]
    while j > 0:
        up.add(j)
        j = pm.parents[j]
    return np.array([pm.getJointId(n) in up for n in joint_names], bool)


def robot_robot_sweep_issues(world: CollisionWorld, trajectories: Mapping[str, object],
                             labels: Mapping[str, Mapping[int, tuple]], *, margin_mm: float = 1.0,
                             stats: dict | None = None) -> dict[str, list[PointIssue]]:
    """Robot–robot contacts of robots moving at the same time (all start at t = 0, a
    finished robot holds its last position), every time step covered by conservative
    advancement on each pair of geometries' distance (bounded, fcl where the bound cannot
    clear; a pair's motion bound counts only the joints that move its two geometries).
    Issues go to the first robot of each pair (by name), labelled with its seam and
    motion."""
    from olp_core.check.sweep_skip import advance2, skip_robot_pair

    names = sorted(trajectories)
    out: dict[str, list[PointIssue]] = {n: [] for n in names}
    if len(names) < 2 or not world.options.robot_robot:
        return out
    dt = min(trajectories[n].dt_s for n in names)
    steps = max(round(trajectories[n].duration_s / dt) + 1 for n in names)
    groups = {n: _groups(world, n, list(trajectories[n].joint_names)) for n in names}
    try:
        robs = {n: _Robot(world, n, list(trajectories[n].joint_names)) for n in names}
    except (RobotModelError, ValueError):  # a joint or shape the bounds do not cover: fcl throughout
        from olp_core.check import sweep_fcl

        return sweep_fcl.robot_robot_sweep_issues(world, trajectories, labels, margin_mm=margin_mm, stats=stats)
    # per robot: positions on the common clock, cumulative joint motion, per-geometry weights
    pos: dict[str, np.ndarray] = {}
    cols: dict[str, np.ndarray] = {}
    weights: dict[str, np.ndarray] = {}
    for n in names:
        tr = trajectories[n]
        idx = np.minimum(len(tr.positions) - 1, np.round(np.arange(steps) * dt / tr.dt_s).astype(int))
        p = np.ascontiguousarray(np.asarray(tr.positions, float)[idx])
        pos[n] = p
        gr = groups[n]
        c = np.zeros((steps, p.shape[1]))
        if steps > 1:
            np.cumsum(np.abs(np.diff(p, axis=0)) * gr.rad, axis=0, out=c[1:])
        cols[n] = c
        r = np.maximum(gr.r_arm, gr.r_tool)
        weights[n] = np.array([np.where(_ancestor_columns(world, n, list(tr.joint_names), x), r, 0.0)
                               for x in range(robs[n].n)]).reshape(robs[n].n, -1)
    margin = margin_mm / 1000.0
    clear = margin + BAND_M
    need = world.options.clearance_mm.robot_robot / 1000.0  # the clearance between two robots, m
    refine = max(REFINE_M, clear + need + 0.005)
    tested = 0
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            ra, rb = robs[a], robs[b]
            ra._k = rb._k = ra.poses_k = rb.poses_k = -1  # poses are per step of this pair's clock
            tr_a = trajectories[a]
            # the distance is over the bodies (tips left out), the contacts over every
            # geometry except pairs both fixed to {W}
            body_pairs = [(x, y) for x in range(ra.n) if x != ra.rg.tip for y in range(rb.n) if y != rb.rg.tip]
            bi = np.array([p[0] for p in body_pairs], np.int64)
            bj = np.array([p[1] for p in body_pairs], np.int64)
            wa = np.array([weights[a][x] for x, _ in body_pairs]).reshape(len(body_pairs), -1)
            wb = np.array([weights[b][y] for _, y in body_pairs]).reshape(len(body_pairs), -1)
            due = np.zeros(len(body_pairs), np.int64)
            last = np.zeros(len(body_pairs), np.int64)
            body_index = {pr: n for n, pr in enumerate(body_pairs)}
            contact_pairs = [(x, y) for x in range(ra.n) for y in range(rb.n)
                             if ra.rg.joints[x] != 0 or rb.rg.joints[y] != 0]
            c_i = np.array([p[0] for p in contact_pairs], np.int64)
            c_j = np.array([p[1] for p in contact_pairs], np.int64)
            c_body = np.array([body_index.get(p, -1) for p in contact_pairs], np.int64)
            moved_a = [np.nonzero(weights[a][x])[0] for x in range(ra.n)]
            moved_b = [np.nonzero(weights[b][y])[0] for y in range(rb.n)]
            cache: dict[tuple, float | bool] = {}

            def exact(kind, x, y, k, va, vb, _ra=ra, _rb=rb, _ma=moved_a, _mb=moved_b, _cache=cache):
                """fcl distance or collide of pair (x, y) at step k; the same as at the last
                step where the joints moving x and y had the same values."""
                key = (kind, x, y, va[_ma[x]].tobytes(), vb[_mb[y]].tobytes())
                if key not in _cache:
                    _ra.place(k, va, (x,))
                    _rb.place(k, vb, (y,))
                    fa, fb = _ra.rg.objects[x], _rb.rg.objects[y]
                    _ra.counts["fcl_" + kind] += 1
                    _cache[key] = _fcl_distance(fa, fb) if kind == "distance" else _fcl_collide(fa, fb)
                return _cache[key]

            runs = _Runs(dt)
            bufs = np.empty((ra.n, 4, 4)), np.empty((rb.n, 4, 4))
            k = 0
            while k < steps:
                tested += 1
                va, vb = pos[a][k], pos[b][k]
                pa, pb = ra.pose(k, va), rb.pose(k, vb)
                unproven = due <= k
                open_ = np.nonzero(unproven)[0]
                low = _pair_bounds(ra, pa, rb, pb, bi[open_], bj[open_], refine) - need
                touching = False
                near: list[tuple[int, float]] = []
                for n, lo in zip(open_.tolist(), low.tolist()):
                    if lo > clear:
                        due[n] = advance2(cols[a], wa[n], cols[b], wb[n], k, lo, margin, BAND_M)
                        last[n] = k
                        continue
                    d = exact("distance", *body_pairs[n], k, va, vb)
                    if need > 0.0 and d < need:
                        near.append((n, d))
                    if d - need <= margin:
                        touching = True
                        due[n] = k + 1
                    else:
                        due[n] = advance2(cols[a], wa[n], cols[b], wb[n], k, d - need, margin, BAND_M)
                        last[n] = k
                keys: dict[tuple, tuple] = {}
                if touching:
                    ka = min(len(tr_a.positions) - 1, round(k * dt / tr_a.dt_s))
                    seam, point, line = _label(tr_a, ka, labels.get(a, {}))
                    # pairs proven apart cannot touch; the others are bounded, then collided
                    cand = np.nonzero((c_body < 0) | unproven[np.maximum(c_body, 0)])[0]
                    cl = _pair_bounds(ra, pa, rb, pb, c_i[cand], c_j[cand])
                    found = [contact_pairs[m] for m in cand[cl <= BAND_M].tolist()
                             if exact("collide", *contact_pairs[m], k, va, vb)]
                    for c in _unique([Contact("robot", ra.rg.labels[x], rb.rg.labels[y]) for x, y in sorted(found)]):
                        keys[(c.kind, c.a, c.b, line)] = (f"{c.a} touches {c.b}", seam, point) if need == 0.0 else \
                            (f"{c.a} touches {c.b}", seam, point, (0.0, need * 1000.0))
                    for n, d in sorted(near, key=lambda t: body_pairs[t[0]]):  # nearer than the clearance
                        x, y = body_pairs[n]
                        key = ("robot", ra.rg.labels[x], rb.rg.labels[y], line)
                        prev = keys.get(key)
                        dm = max(0.0, d) * 1000.0
                        if prev is None or (len(prev) > 3 and dm < prev[3][0]):
                            keys[key] = (f"{key[1]} touches {key[2]}", seam, point, (dm, need * 1000.0))
                runs.step(k, keys)
                if touching:
                    k += 1
                    continue
                nxt = int(due.min()) if len(due) else steps
                if nxt >= steps and k < steps - 1:
                    nxt = steps - 1
                k = max(k + 1, nxt)
                if k < steps:  # on through the steps the bounds alone prove free
                    k, n = skip_robot_pair(k, pos[a], pos[b], _chain_arrays(ra.chain), _chain_arrays(rb.chain),
                                           ra.kinds, ra.params, ra.radii, rb.kinds, rb.params, rb.radii, bi, bj, wa,
                                           wb, due, last, cols[a], cols[b], margin, BAND_M, refine, need, bufs[0],
                                           bufs[1])
                    tested += n
            out[a].extend(runs.finish())
    if stats is not None:
        stats.update({"robot_robot_tested": int(tested), "steps": int(steps),
                      "fcl_distance": sum(r.counts["fcl_distance"] for r in robs.values()),
                      "fcl_collide": sum(r.counts["fcl_collide"] for r in robs.values())})
    return out


def _chain_arrays(ch) -> tuple:
    return (ch.parent, ch.placement, ch.kind, ch.axis, ch.column, ch.scale, ch.home, ch.world, ch.geom_joint,
            ch.geom_placement)
