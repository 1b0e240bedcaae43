"""Project-level promises: CI runs the README's test command; the README's commands exist."""

from conftest import REPO

TEST_COMMAND = "python3 -m venv .venv && .venv/bin/pip install -e '.[test]' && .venv/bin/python -m pytest"


def test_ci_runs_exactly_the_readme_test_command():
    readme = (REPO / "README.md").read_text()
    ci = (REPO / ".ci" / "run").read_text()
    assert f"    {TEST_COMMAND}\n" in readme
    assert ci.rstrip().splitlines()[-1] == TEST_COMMAND


def test_the_build_command_builds_every_registered_unit(tmp_path, capsys):
    from fmus.registry import UNITS
    from orchestrator.cli import main

    assert main(["build", "--out", str(tmp_path)]) == 0
    assert sorted(p.stem for p in tmp_path.glob("*.fmu")) == sorted(UNITS)
    assert main(["build", "NoSuchUnit", "--out", str(tmp_path)]) == 2


def test_run_plot_and_check_swap_commands_work_on_the_generated_system(tmp_path, built, capsys, ssp_archives):
    from orchestrator.cli import main

    system = str(REPO / "ssp" / "oscillator_pair.ssp")
    output = tmp_path / "pair.h5"
    assert main(["run", system, "--stop-time", "0.5", "--output", str(output),
                 "--param", "b.damping=1.5", "--report", str(tmp_path / "report.json")]) == 0
    text = capsys.readouterr().out
    assert "completed at t = 0.5 s" in text and "coupling error estimate" in text
    import json
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["accepted_steps"] == 50 and report["status"] == "completed"
    assert main(["plot", str(output), "a.*", "--out", str(tmp_path / "pair.png")]) == 0
    assert (tmp_path / "pair.png").stat().st_size > 10_000
    assert main(["check-swap", system, f"b={built('StubEngine')}"]) == 1
    assert "no variable 'v'" in capsys.readouterr().out
    assert main(["run", system, "--param", "nosuch.x=1"]) == 2
