"""Whether a run's programs are fit to run: the run's problems, its exit code, its last line.

A run is ``ok`` when its check stage (if any) found no collision and no unreachable point,
and its controller link (if any) ran every program to its end without an error. The
problems are read from the core's typed artifacts only — the check's
:class:`~olp_core.stages.RobotCheck` ``collisions`` and ``unreachable`` (counted by their
``reason`` code), the link's :class:`~olp_core.stages.RobotRun` ``transferred``,
``executed``, ``lines_executed``, ``errors`` and ``collisions`` — never from a plugin's
``extra`` payload.

Exit codes of ``olp run`` (:data:`EXIT_CODES`): 0 the programs were written and nothing
found a problem; 1 an internal failure; 2 bad input; :data:`EXIT_NOT_VERIFIED` (3) the
programs were written (the output folder is in place) but the check or the controller
found a problem. ``--allow-issues`` (or ``allow_issues: true`` in the job) makes such a run
exit 0; ``summary.json`` still says ``"ok": false`` and the last line still names the problems.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from olp_core.stages import CheckReport, LinkReport

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_NOT_VERIFIED = 3
EXIT_CODES = {
    EXIT_OK: "success: programs written, and every check and controller run found nothing wrong",
    EXIT_INTERNAL: "internal failure",
    EXIT_BAD_INPUT: "bad input (a CAD file, job or option): one line naming the file, line and what was expected",
    EXIT_NOT_VERIFIED: "programs written but not verified: the check stage found collisions or unreachable points, "
                       "or the controller stopped a program or reported a problem (the output folder is in place)",
}

_MAX_LINE_REASONS = 4


def _per_robot(counts: dict[str, int]) -> str:
    return ", ".join(f"{r} {n:,}" for r, n in counts.items() if n)


def check_problems(check: "CheckReport") -> tuple[list[str], dict[str, dict[str, Any]]]:
    """The check's problems: the reasons (one line per kind of problem) and per robot the
    counts (``collisions``, ``unreachable``, ``by_reason``: issues by their reason code)."""
    robots: dict[str, dict[str, Any]] = {}
    collisions: dict[str, int] = {}
    unreachable: dict[str, int] = {}
    hit_seams: set[str] = set()
    for r in check.robots:
        by_reason = Counter(i.reason for i in [*r.collisions, *r.unreachable])
        if r.collisions or r.unreachable:
            robots[r.robot] = {"collisions": len(r.collisions), "unreachable": len(r.unreachable),
                               "by_reason": dict(sorted(by_reason.items()))}
        collisions[r.robot] = len(r.collisions)
        unreachable[r.robot] = len(r.unreachable)
        hit_seams |= {i.seam for i in r.collisions if i.seam is not None}
    reasons = []
    n = sum(collisions.values())
    if n:
        on = f" on {len(hit_seams)} seam(s)" if hit_seams else ""
        reasons.append(f"check ({check.checker}): {n:,} collision(s){on} ({_per_robot(collisions)})")
    n = sum(unreachable.values())
    if n:
        reasons.append(f"check ({check.checker}): {n:,} unreachable point(s) ({_per_robot(unreachable)})")
    return reasons, robots


def link_problems(link: "LinkReport") -> tuple[list[str], dict[str, dict[str, Any]]]:
    """The controller link's problems per robot: a program not transferred, stopped before
    its end (``lines_executed`` set, ``executed`` false), with errors, or with collisions the
    controller reported. Returns the reasons (one line per robot) and per robot the counts
    (``controller_stopped`` 0/1, ``controller_errors``, ``controller_collisions``,
    ``not_transferred`` 0/1)."""
    reasons: list[str] = []
    robots: dict[str, dict[str, Any]] = {}
    for r in link.robots:
        stopped = r.transferred and r.lines_executed is not None and not r.executed
        if not (stopped or r.errors or r.collisions or not r.transferred):
            continue
        robots[r.robot] = {"controller_stopped": int(stopped), "controller_errors": len(r.errors),
                           "controller_collisions": r.collisions, "not_transferred": int(not r.transferred)}
        first = f": {r.errors[0]}" if r.errors else ""
        if not r.transferred:
            what = "program not transferred"
        elif stopped:
            what = f"stopped after {r.lines_executed:,} line(s), before the end of the program"
        elif r.errors:
            what = f"{len(r.errors)} controller error(s)"
        else:
            what = "ran to its end"
        if r.collisions:
            what += f"; the controller reported collisions on {r.collisions:,} program line(s)"
        reasons.append(f"link ({link.link}): {r.robot} {r.program}: {what}{first}")
    return reasons, robots


def run_status(check: "CheckReport | None", link: "LinkReport | None", *, allow_issues: bool) -> dict[str, Any]:
    """The ``summary.json`` fields of a run's status: ``ok``, ``exit_code`` (what ``olp run``
    exits with), ``allow_issues``, ``checked`` (a check stage verified the plan),
    ``controller_ran`` (a link stage ran), ``checker`` and ``link`` (their names) and
    ``problems`` (``count``, ``reasons``, per robot the counts by kind)."""
    reasons: list[str] = []
    robots: dict[str, dict[str, Any]] = {}
    count = 0
    if check is not None:
        more, per = check_problems(check)
        reasons += more
        for name, d in per.items():
            robots.setdefault(name, {}).update(d)
            count += d["collisions"] + d["unreachable"]
    if link is not None:
        more, per = link_problems(link)
        reasons += more
        for name, d in per.items():
            robots.setdefault(name, {}).update(d)
            # a program stopped or not transferred is one problem (its error says why), else each error is one
            halted = d["controller_stopped"] or d["not_transferred"]
            count += (1 if halted else d["controller_errors"]) + d["controller_collisions"]
    ok = not reasons
    return {"ok": ok, "exit_code": EXIT_OK if ok or allow_issues else EXIT_NOT_VERIFIED,
            "allow_issues": allow_issues, "checked": check is not None, "controller_ran": link is not None,
            "checker": check.checker if check is not None else None, "link": link.link if link is not None else None,
            "problems": {"count": count, "reasons": reasons, "robots": robots}}


def status_line(summary: dict[str, Any], out_dir: Any) -> str:
    """The last line of ``olp run``: whether the programs are verified, what is wrong, the
    manual-welding share, where the output is, and the exit code."""
    manual = ""
    if summary.get("seams_total"):
        share = summary.get("robot_welded_share")
        pct = f", {100 * share:.1f} % of the weld length" if share is not None else ""
        n_manual = summary["seams_total"] - summary["seams_achieved"]
        manual = f"; robots weld {summary['seams_achieved']} of {summary['seams_total']} seams{pct}"
        if n_manual:
            manual += f", {n_manual} on the manual-welding list"
    if summary["ok"]:
        ran = f"; every program ran to its end on the controller ({summary['link']})" \
            if summary["controller_ran"] else ""
        if summary["checked"]:
            what = f"verified: the check ({summary['checker']}) found no collision and no unreachable point{ran}"
        else:
            what = f"not checked (the job has no check stage){ran}"
        return f"ok: {what}{manual}; output in {out_dir}"
    reasons = summary["problems"]["reasons"]
    shown = "; ".join(reasons[:_MAX_LINE_REASONS])
    if len(reasons) > _MAX_LINE_REASONS:
        shown += f"; and {len(reasons) - _MAX_LINE_REASONS} more (summary.json)"
    if summary["allow_issues"]:
        tail = f"written to {out_dir} for exploration (issues allowed: exit {summary['exit_code']})"
    else:
        tail = f"written to {out_dir} for exploration only (exit {summary['exit_code']})"
    return f"NOT VERIFIED: {shown}{manual}; programs {tail}"
