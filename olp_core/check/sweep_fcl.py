"""Reference implementation of the collision sweep: conservative advancement with an fcl
distance for every geometry group at every tested sample.

:mod:`olp_core.check.sweep` replaces it in the checker (same reported intervals, bounds
instead of most fcl queries); this one stays as the plain statement of what the sweep
reports, for tests and ``bench/collision.py``.

Testing each 16 ms sample of fr65's programs (about a million of them, most while the
torch crawls along a weld at 6 mm/s) with python-fcl would take minutes. Instead, at a
tested sample the robot's **clearance** d to the plates is measured (``fcl`` distance),
and the next samples are skipped while no point of the robot can have moved d (minus a
margin): a sample that is skipped is *proven* free, not guessed.

How far a robot's geometry can move between two samples (upper bounds, metres):

- **tool** (geometries fixed to the last arm joint: link 6, flange, torch): where the TCP
  pose of every sample is known (the Cartesian moves, from the move's own path), a point
  at distance ρ from the TCP moves at most ``|Δp_tcp| + Δθ·ρ`` (Δθ the rotation between
  the two TCP orientations, rad); elsewhere the joint bound below.
- **everything else** (and the tool during joint moves): joint j turning by Δq_j moves a
  point of geometry g by at most ``R_gj·|Δq_j|`` (prismatic: ``|Δq_j|``), with
  ``R_gj`` = the sum of the joint offsets from j down to g's joint plus g's bounding
  radius about that joint (triangle inequality along the chain; configuration-free).

Distances are sums of these per-sample bounds between the tested sample and a later one,
so a sample k is skipped only when ``bound(tested → k) < d − margin``.

The torch **tip** (the wire stick-out, :data:`~olp_core.collision.robot_instance.TORCH_TIP`)
is left out of the test on the lines where it is meant to touch (weld, touch search, the
last move onto the seam and the first off it; :data:`~olp_core.check.program_motion.
CONTACT_KINDS`); everywhere else it is a collision like any other geometry.

Self-collisions are tested at the tested samples (the arm's own links come close only
slowly); robot–robot contacts (robots started together at t = 0) by the same advancement
on the distance between the two robots, bounded by the sum of both robots' joint bounds.

Reports: one :class:`~olp_core.stages.PointIssue` per touching pair and contiguous run of
samples on one program line (as :mod:`olp_core.collision.along` does).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from olp_core.collision.along import _Runs
from olp_core.collision.world import CollisionWorld
from olp_core.stages import PointIssue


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
    managers: dict


def _geometry_radius(go) -> tuple[np.ndarray, float]:
    """Centre (in its joint frame, m) and radius (m) of a geometry's bounding sphere."""
    g = go.geometry
    g.computeLocalAABB()
    c = go.placement.translation + go.placement.rotation @ np.asarray(g.aabb_center, float)
    return np.asarray(c, float), float(g.aabb_radius)


def _groups(world: CollisionWorld, robot: str, joint_names: list[str]) -> _Groups:
    import fcl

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

    def manager(idx):
        m = fcl.DynamicAABBTreeCollisionManager()
        objs = [rg.objects[i] for i in idx]
        if objs:
            m.registerObjects(objs)
        m.setup()
        return m, objs

    tip = rg.tip
    tool_no_tip = [i for i in tool if i != tip]
    managers = {"arm": manager(arm), "tool": manager(tool_no_tip),
                "tool_tip": manager(tool_no_tip + ([tip] if tip is not None else []))}
    return _Groups(tool_no_tip, arm, tip, r_arm, np.maximum(r_tool, 0.0), rho, rad, managers)


def _distance(manager_objs, plates) -> float:
    """Smallest distance (m) between a group's objects and the plate manager."""
    import fcl

    m, objs = manager_objs
    if not objs:
        return float("inf")
    m.update()
    data = fcl.DistanceData(fcl.DistanceRequest())
    m.distance(plates, data, fcl.defaultDistanceCallback)
    return float(data.result.min_distance)


def _rotation_angles(r: np.ndarray) -> np.ndarray:
    """Rotation angles (rad) between consecutive rotation matrices (K, 3, 3) → (K-1,)."""
    rel = np.einsum("kji,kjl->kil", r[:-1], r[1:])
    c = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return np.arccos(c)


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


def sweep_issues(world: CollisionWorld, traj, labels: Mapping[int, tuple], contact_lines: set[int], *,
                 tcp_poses: np.ndarray | None = None, margin_mm: float = 1.0, contact_stride: int = 8,
                 stats: dict | None = None) -> list[PointIssue]:
    """Robot–block and self-collisions of one robot along every sample of ``traj``.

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
    stats : filled with the numbers of samples, tested samples, samples in contact,
        self-distance tests and arm clearance measurements (the tool's is measured at every
        tested sample, the arm's only when its last clearance no longer covers the motion).
    """
    g = _groups(world, traj.robot, list(traj.joint_names))
    rg = world._robots[traj.robot]
    plates = world._plate_manager
    pos = np.asarray(traj.positions, float)
    k_all = len(pos)
    cum_arm, cum_tool = motion_bounds(g, pos, tcp_poses)
    margin = margin_mm / 1000.0
    runs = _Runs(traj.dt_s)
    line_arr = np.asarray(traj.line, int) if len(traj.line) else np.zeros(k_all, int)
    contact = np.isin(line_arr, np.fromiter(contact_lines, int, len(contact_lines))) if contact_lines else \
        np.zeros(k_all, bool)
    tested = in_contact = self_tested = 0
    pairs = _self_pairs(world, traj.robot) if world.options.self_collision else []
    # self pairs grouped by the joints that move one geometry relative to the other (those
    # below their common ancestor): the relative motion is bounded by those joints alone
    self_groups = _self_pair_groups(world, traj.robot, list(traj.joint_names), pairs, g, pos)
    next_self = 0
    # the arm is far from the plates most of the time while the torch is near them: its
    # clearance is measured only once the motion since its last measurement could use it up
    arm_due, arm_at, arm_d, arm_tested = 0, 0, float("inf"), 0
    line_change = np.concatenate([np.nonzero(np.diff(line_arr))[0] + 1, [k_all]]) if k_all else np.zeros(1, int)
    flips = np.nonzero(contact[1:] != contact[:-1])[0] + 1  # samples where the tip rule changes
    k = 0
    while k < k_all:
        world.place(traj.robot, pos[k], traj.joint_names)
        tested += 1
        at_seam = bool(contact[k])
        if not world._plates:
            d_arm = float("inf")
        elif k >= arm_due:  # the arm's last clearance no longer covers this sample: measure it
            d_arm = arm_d = _distance(g.managers["arm"], plates)
            arm_at = k
            arm_tested += 1
            arm_due = int(np.searchsorted(cum_arm, cum_arm[k] + d_arm - margin, side="left")) \
                if d_arm > margin else k + 1
        else:  # a lower bound of the arm's clearance, still above the margin
            d_arm = arm_d - (cum_arm[k] - cum_arm[arm_at])
        d_tool = _distance(g.managers["tool" if at_seam else "tool_tip"], plates) if world._plates else float("inf")
        keys: dict[tuple, tuple[str, str | None, str | None]] = {}
        touching = min(d_arm, d_tool) <= margin
        d_self = float("inf")
        if pairs and k >= next_self:
            self_tested += 1
            next_self = k_all
            for grp_pairs, cum_rel in self_groups:
                d_g = _self_distance(world, traj.robot, grp_pairs)
                d_self = min(d_self, d_g)
                nk = int(np.searchsorted(cum_rel, cum_rel[k] + d_g - margin, side="left")) if d_g > margin else k + 1
                next_self = min(next_self, nk)
        if touching or d_self <= margin:
            seam, point, line = _label(traj, k, labels)
            contacts = world.block_contacts(traj.robot, at_seam) if touching else []
            if d_self <= margin:
                contacts += world.self_contacts(traj.robot)
            for c in contacts:
                if c.accepted or (at_seam and g.tip is not None and c.a == rg.labels[g.tip]):
                    continue
                keys[(c.kind, c.a, c.b, line)] = (f"{c.a} touches {c.b}", seam, point)
        runs.step(k, keys)
        if touching or d_self <= margin:
            in_contact += 1
            # inside a contact run: every contact_stride-th sample, never past the line's end
            end = int(line_change[np.searchsorted(line_change, k, side="right")])
            nk = min(k + contact_stride, end)
            k = nk if nk < k_all else (k_all - 1 if k < k_all - 1 else k_all)
            continue
        # the next sample that could be closer than the measured clearance
        nxt = k_all if not pairs else max(k + 1, next_self)
        for cum, d in ((cum_arm, d_arm), (cum_tool, d_tool)):
            if np.isfinite(d):
                nxt = min(nxt, int(np.searchsorted(cum, cum[k] + d - margin, side="left")))
        # never step over a change of the tip rule (contact lines)
        c = int(np.searchsorted(flips, k, side="right"))
        if c < len(flips):
            nxt = min(nxt, int(flips[c]))
        if nxt >= k_all and k < k_all - 1:
            nxt = k_all - 1
        k = max(k + 1, nxt)
    if stats is not None:
        stats.update({"samples": int(k_all), "tested": int(tested), "in_contact": int(in_contact),
                      "self_tested": int(self_tested), "arm_tested": int(arm_tested)})
    return runs.finish()


def _self_pairs(world: CollisionWorld, robot: str) -> list[tuple[int, int]]:
    """Index pairs of the robot's geometries that self-collision checks (not allowed)."""
    rg = world._robots[robot]
    n = len(rg.objects)
    return [(i, j) for i in range(n) for j in range(i + 1, n) if (i, j) not in rg.allowed]


def _self_pair_groups(world: CollisionWorld, robot: str, joint_names: list[str], pairs, g: "_Groups",
                      pos: np.ndarray) -> list[tuple[list[tuple[int, int]], np.ndarray]]:
    """Self pairs grouped by the set of joints between the two geometries, each group with
    the cumulative bound (m) of their relative motion: the sum over those joints of
    (R of either geometry about the joint)·|Δq| (both geometries' bounds, so twice R)."""
    rg = world._robots[robot]
    pm = rg.inst.pin_model
    jid = [pm.getJointId(n) for n in joint_names]

    def chain(j: int) -> set[int]:
        out = set()
        while j > 0:
            out.add(j)
            j = pm.parents[j]
        return out

    groups: dict[tuple[int, ...], list[tuple[int, int]]] = {}
    for i, j in pairs:
        ci, cj = chain(rg.joints[i]), chain(rg.joints[j])
        between = (ci | cj) - (ci & cj)
        mask = tuple(k for k, x in enumerate(jid) if x in between)
        groups.setdefault(mask, []).append((i, j))
    r = 2.0 * np.maximum(g.r_arm, g.r_tool)
    dq = np.abs(np.diff(pos, axis=0)) * g.rad if len(pos) > 1 else np.zeros((0, len(jid)))
    out = []
    for mask, prs in sorted(groups.items()):
        cols = list(mask)
        rate = dq[:, cols] @ r[cols] if cols else np.zeros(len(dq))
        out.append((prs, np.concatenate([[0.0], np.cumsum(rate)])))
    return out


def _self_distance(world: CollisionWorld, robot: str, pairs) -> float:
    """Smallest distance (m) between the checked self-collision pairs at the last placement."""
    import fcl

    rg = world._robots[robot]
    req = fcl.DistanceRequest()
    best = float("inf")
    for i, j in pairs:
        res = fcl.DistanceResult()
        best = min(best, float(fcl.distance(rg.objects[i], rg.objects[j], req, res)))
        if best <= 0.0:
            break
    return best


def robot_robot_sweep_issues(world: CollisionWorld, trajectories: Mapping[str, object],
                             labels: Mapping[str, Mapping[int, tuple]], *, margin_mm: float = 1.0,
                             stats: dict | None = None) -> dict[str, list[PointIssue]]:
    """Robot–robot contacts of robots moving at the same time (all start at t = 0, a
    finished robot holds its last position), every time step covered by conservative
    advancement on the pair's distance. Issues go to the first robot of each pair (by
    name), labelled with its seam and motion."""
    import fcl

    names = sorted(trajectories)
    out: dict[str, list[PointIssue]] = {n: [] for n in names}
    if len(names) < 2 or not world.options.robot_robot:
        return out
    dt = min(trajectories[n].dt_s for n in names)
    steps = max(round(trajectories[n].duration_s / dt) + 1 for n in names)
    groups = {n: _groups(world, n, list(trajectories[n].joint_names)) for n in names}
    # per robot: positions on the common clock and the whole-robot joint bound
    cum: dict[str, np.ndarray] = {}
    pos: dict[str, np.ndarray] = {}
    for n in names:
        tr = trajectories[n]
        idx = np.minimum(len(tr.positions) - 1, np.round(np.arange(steps) * dt / tr.dt_s).astype(int))
        p = np.asarray(tr.positions, float)[idx]
        pos[n] = p
        gr = groups[n]
        r = np.maximum(gr.r_arm, gr.r_tool)
        cum[n] = np.concatenate([[0.0], np.cumsum((np.abs(np.diff(p, axis=0)) * gr.rad) @ r)])
    margin = margin_mm / 1000.0
    tested = 0
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            runs = _Runs(dt)
            tr_a = trajectories[a]
            ma = world._robots[a].body_manager
            mb = world._robots[b].body_manager
            k = 0
            both = cum[a] + cum[b]
            while k < steps:
                world.place(a, pos[a][k], tr_a.joint_names)
                world.place(b, pos[b][k], trajectories[b].joint_names)
                tested += 1
                data = fcl.DistanceData(fcl.DistanceRequest())
                ma.distance(mb, data, fcl.defaultDistanceCallback)
                d = float(data.result.min_distance)
                keys: dict[tuple, tuple[str, str | None, str | None]] = {}
                if d <= margin:
                    ka = min(len(tr_a.positions) - 1, round(k * dt / tr_a.dt_s))
                    seam, point, line = _label(tr_a, ka, labels.get(a, {}))
                    for c in world.robot_contacts(a, b):
                        keys[(c.kind, c.a, c.b, line)] = (f"{c.a} touches {c.b}", seam, point)
                runs.step(k, keys)
                if d <= margin:
                    k += 1
                    continue
                nxt = int(np.searchsorted(both, both[k] + d - margin, side="left"))
                if nxt >= steps and k < steps - 1:
                    nxt = steps - 1
                k = max(k + 1, nxt)
            out[a].extend(runs.finish())
    if stats is not None:
        stats.update({"robot_robot_tested": int(tested), "steps": int(steps)})
    return out
