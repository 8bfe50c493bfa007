"""The run's honest status: exit 3 when the check or the controller finds problems,
--allow-issues / the job's allow_issues, summary.json's ok and problems, the last line."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from olp_core import hookimpl
from olp_core.cli import build_app
from olp_core.run_status import EXIT_NOT_VERIFIED, link_problems, run_status, status_line
from olp_core.stages import (Checker, CheckReport, ControllerLink, LinkReport, Options, PointIssue, RobotCheck,
                             RobotRun)
from olp_core.testing import TOY_JOB, toy_plugins, write_toy_job

runner = CliRunner()


class ToyChecker(Checker):
    """Reports ``collide`` collisions on the first seam of every robot and ``unreachable``
    unreachable points; counts 4 points per seam."""

    class Options(Options):
        collide: int = 0
        unreachable: int = 0

    def run(self, inputs, ctx):
        robots = []
        for r in inputs.plan.robots:
            first = r.seams[0].seam if r.seams else None
            points = 4 * len(r.seams)
            rc = RobotCheck(robot=r.robot, points=points, reachable=points - self.options.unreachable)
            rc.collisions = [PointIssue(seam=first, point="start", reason="collision", detail=f"link_{i} touches A")
                             for i in range(self.options.collide)]
            rc.unreachable = [PointIssue(seam=first, point="end", reason="out_of_reach", detail="too far")
                              for _ in range(self.options.unreachable)]
            robots.append(rc)
        return CheckReport(checker="toy-check", robots=robots)


class ToyLink(ControllerLink):
    """Runs every program: to its end, or (``stop_after``) stopped after that many lines."""

    class Options(Options):
        stop_after: int | None = None

    def run(self, inputs, ctx):
        runs = []
        for w in inputs.programs.written:
            n = self.options.stop_after
            if n is None:
                runs.append(RobotRun(robot=w.robot, program=w.name, transferred=True, executed=True,
                                     lines_executed=26, cycle_time_s=12.5))
            else:
                runs.append(RobotRun(robot=w.robot, program=w.name, transferred=True, executed=False,
                                     lines_executed=n, errors=[f"{w.name}.txt:{n + 1}: collision: link_4 touches A"]))
        return LinkReport(link="toy-link", robots=runs)


class CheckPlugin:
    @hookimpl
    def olp_register_checkers(self, register):
        register("toy-check", ToyChecker)

    @hookimpl
    def olp_register_controller_links(self, register):
        register("toy-link", ToyLink)


def plugins():
    return toy_plugins(("toy-check", CheckPlugin()))


def job_with(tmp_path, *, check: str | None = None, link: str | None = None, top: str = "") -> str:
    text = TOY_JOB
    if check is not None:
        text = text.replace("  - stage: write\n", f"  - stage: check\n    use: toy-check\n    options: {check}\n"
                                                  "  - stage: write\n")
    if link is not None:
        text += f"  - stage: link\n    use: toy-link\n    options: {link}\n"
    return str(write_toy_job(tmp_path, job=top + text))


def invoke(*args):
    return runner.invoke(build_app(plugins), [str(a) for a in args])


def last_line(res) -> str:
    return [ln for ln in res.stdout.splitlines() if ln.strip()][-1]


def test_a_check_that_finds_a_collision_exits_3_and_says_so_last(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path, check="{collide: 2}"), "--out", out)
    assert res.exit_code == EXIT_NOT_VERIFIED == 3, res.output
    line = last_line(res)
    assert line.startswith("NOT VERIFIED: check (toy-check): 2 collision(s) on 1 seam(s) (R1 2)")
    assert f"programs written to {out} for exploration only (exit 3)" in line
    summary = json.loads((out / "summary.json").read_text())  # the output is moved into place all the same
    assert summary["ok"] is False and summary["exit_code"] == 3 and summary["allow_issues"] is False
    assert summary["problems"] == {
        "count": 2, "reasons": ["check (toy-check): 2 collision(s) on 1 seam(s) (R1 2)"],
        "robots": {"R1": {"collisions": 2, "unreachable": 0, "by_reason": {"collision": 2}}}}
    assert (out / "programs" / "block_R1.txt").is_file()


def test_allow_issues_exits_0_but_summary_and_last_line_still_say_what_is_wrong(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path, check="{collide: 1, unreachable: 3}"), "--out", out, "--allow-issues")
    assert res.exit_code == 0, res.output
    line = last_line(res)
    assert line.startswith("NOT VERIFIED: check (toy-check): 1 collision(s) on 1 seam(s) (R1 1); "
                           "check (toy-check): 3 unreachable point(s) (R1 3)")
    assert line.endswith("for exploration (issues allowed: exit 0)")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ok"] is False and summary["exit_code"] == 0 and summary["allow_issues"] is True
    assert summary["problems"]["count"] == 4
    assert summary["problems"]["robots"]["R1"]["by_reason"] == {"collision": 1, "out_of_reach": 3}


def test_the_job_option_allow_issues_does_what_the_flag_does(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path, check="{collide: 1}", top="allow_issues: true\n"), "--out", out, "--json")
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)  # stdout stays JSON; the status line goes to stderr
    assert summary["ok"] is False and summary["allow_issues"] is True
    assert res.stderr.strip().splitlines()[-1].startswith("NOT VERIFIED: check (toy-check): 1 collision(s)")


def test_a_bad_allow_issues_value_is_bad_input_before_anything_runs(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path, check="{}", top="allow_issues: sometimes\n"), "--out", out)
    assert res.exit_code == 2
    assert "allow_issues" in res.stderr and ":1" in res.stderr and "Traceback" not in res.output
    assert not out.exists()


def test_a_clean_check_and_controller_run_exit_0_and_say_verified(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path, check="{}", link="{}"), "--out", out)
    assert res.exit_code == 0, res.output
    assert last_line(res) == ("ok: verified: the check (toy-check) found no collision and no unreachable point; "
                              "every program ran to its end on the controller (toy-link); robots weld 2 of 2 seams, "
                              f"100.0 % of the weld length; output in {out}")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ok"] is True and summary["exit_code"] == 0 and summary["problems"]["count"] == 0
    assert summary["checked"] is True and summary["controller_ran"] is True


def test_a_program_the_controller_stops_exits_3_naming_robot_and_line(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path, check="{}", link="{stop_after: 7}"), "--json", "--out", out)
    assert res.exit_code == 3, res.output
    summary = json.loads(res.stdout)
    assert summary["problems"]["reasons"] == [
        "link (toy-link): R1 block_R1: stopped after 7 line(s), before the end of the program: "
        "block_R1.txt:8: collision: link_4 touches A"]
    assert summary["problems"]["robots"]["R1"] == {"controller_stopped": 1, "controller_errors": 1,
                                                   "controller_collisions": 0, "not_transferred": 0}
    assert summary["problems"]["count"] == 1
    assert "R1 block_R1: stopped after 7 line(s)" in res.stderr.strip().splitlines()[-1]


def test_a_job_without_check_or_link_is_ok_but_says_it_was_not_checked(tmp_path):
    out = tmp_path / "o"
    res = invoke("run", job_with(tmp_path), "--out", out)
    assert res.exit_code == 0, res.output
    assert last_line(res).startswith("ok: not checked (the job has no check stage)")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ok"] is True and summary["checked"] is False and summary["controller_ran"] is False


def test_link_problems_read_only_the_typed_fields():
    link = LinkReport(link="l", robots=[
        RobotRun(robot="A", program="pa", transferred=True, executed=True, lines_executed=10),  # fine
        RobotRun(robot="B", program="pb", transferred=True),  # a transfer-only link: fine
        RobotRun(robot="C", program="pc", transferred=False, errors=["refused: disk full"]),
        RobotRun(robot="D", program="pd", transferred=True, executed=True, lines_executed=10, collisions=3,
                 extra={"collisions": "a plugin's payload is never read"}),
    ])
    reasons, robots = link_problems(link)
    assert reasons == ["link (l): C pc: program not transferred: refused: disk full",
                       "link (l): D pd: ran to its end; the controller reported collisions on 3 program line(s)"]
    assert set(robots) == {"C", "D"}
    status = run_status(None, link, allow_issues=False)
    assert status["ok"] is False and status["exit_code"] == 3 and status["checked"] is False
    assert status["problems"]["count"] == 1 + 3  # C not transferred (its error says why), D 3 collision lines
    line = status_line({**status, "seams_total": 0}, "out/x")
    assert line == ("NOT VERIFIED: link (l): C pc: program not transferred: refused: disk full; link (l): D pd: ran "
                    "to its end; the controller reported collisions on 3 program line(s); programs written to out/x "
                    "for exploration only (exit 3)")
