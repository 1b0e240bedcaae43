"""Every way a command line can be wrong reaches the user as one message naming the
argument, file, element or component, with exit status 2 (bad input) or 1 (a failed
run), and no traceback unless --debug asks for one (orchestrator/cli.py).

The systems are the generated ``ssp/oscillator_pair.ssp`` (fixture ``ssp_archives``) and copies of it damaged here.
"""

from __future__ import annotations

import logging
import re
import shutil
import struct
import zipfile

import pytest

from conftest import REPO
from orchestrator import checkpoint as checkpoint_module
from orchestrator import preflight
from orchestrator.cli import main

PAIR = REPO / "ssp" / "oscillator_pair.ssp"


@pytest.fixture
def aerofmu(capsys, caplog, tmp_path, monkeypatch):
    """``aerofmu(*argv)`` -> (exit status, stdout, stderr) in a scratch folder (a run writes
    results/<system>.h5 there by default); asserts no traceback anywhere."""
    monkeypatch.chdir(tmp_path)

    def run(*argv):
        caplog.clear()
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exc:            # argparse's own refusals
            status = exc.code
        out, err = capsys.readouterr()
        assert "Traceback" not in out + err, err
        assert not [r for r in caplog.records if r.exc_info], "a traceback was logged"
        return status, out, err

    return run


def refused(aerofmu, pattern: str, *argv, status: int = 2) -> str:
    code, out, err = aerofmu(*argv)
    assert code == status, (code, out, err)
    assert re.search(pattern, err), f"{pattern!r} not in {err!r}"
    assert err.count("\n") == 1, err                  # one message, one line (argparse's too)
    return err


def run_pair(*extra):
    return ("run", PAIR, "--no-progress", *extra)


# ---------------------------------------------------------------- arguments
@pytest.mark.parametrize("extra, pattern", [
    (["--param", "a.mass=abc"], r"^aerofmu run: parameter a\.mass='abc': Real 'mass' takes a number$"),
    (["--param", "a.mass=nan"], r"parameter a\.mass='nan': Real 'mass' takes a finite number"),
    (["--param", "a.mass=-1"], r"parameter a\.mass='-1': outside \[1e-06, inf\] of Real 'mass'"),
    (["--param", "a.substeps=2.5"], r"parameter a\.substeps='2\.5': Integer 'substeps' takes a whole number"),
    (["--param", "a.substeps=99999999999999999999"], r"Integer 'substeps' takes a 32-bit fmi2Integer, \[-2147483648, 2147483647\]"),
    (["--param", "a.nothing=1"], r"parameter a\.nothing='1': Oscillator\.fmu/modelDescription\.xml has no variable 'nothing'"),
    (["--param", "a.x=1"], r"parameter a\.x='1': 'x' is output/continuous and cannot be given a value"),
    (["--param", "c.mass=1"], r"'c\.mass' names no variable of a component of system 'oscillator_pair'"),
    (["--param", "a.mass"], r"--param 'a\.mass' must be NAME=VALUE"),
    (["--step", "1e-300"], r"the run would take 1e\+300 steps \(1 s / 1e-300 s\), more than the limit of 1e\+08"),
    (["--step", "1e308"], r"step size 1e\+308 s is longer than the run \(0\.0 to 1\.0 s\)"),
    (["--stop-time", "-1"], r"stop time -1\.0 must be after the start time 0\.0"),
    (["--checkpoint-at", "5"], r"checkpoint time\(s\) 5 outside the run \(0 s, 1 s\]"),
    (["--checkpoint-at", "0"], r"checkpoint time\(s\) 0 outside the run"),
    (["--output", "results.txt"], r"results\.txt: unknown results format '\.txt'"),
    (["--scenario", "none.toml"], r"none\.toml: cannot read the scenario \(No such file or directory\)"),
    (["--resume", "none.zip"], r"none\.zip: no such checkpoint file"),
    (["--replace", "a"], r"--replace 'a' must be NAME=VALUE"),
    (["--replace", "ghost=x.fmu"], r"system 'oscillator_pair': no component 'ghost'"),
    (["--newton"], r"--newton needs --algorithm iterative"),
])
def test_bad_run_arguments(aerofmu, extra, pattern, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(aerofmu, pattern, *run_pair(*extra))


@pytest.mark.parametrize("extra, pattern", [
    (["--decimation", "0"], r"argument --decimation: '0' must be >= 1"),
    (["--algorithm", "iterative", "--max-iterations", "0"], r"argument --max-iterations: '0' must be >= 1"),
    (["--rtol", "nan", "--adaptive"], r"argument --rtol: 'nan' is not a finite number"),
    (["--atol", "0"], r"argument --atol: '0' must be positive"),
    (["--rtol=-1e-3"], r"argument --rtol: '-1e-3' must be positive"),
    (["--step", "0"], r"argument --step: '0' must be positive"),
    (["--step", "inf"], r"argument --step: 'inf' is not a finite number"),
    (["--stop-time", "nan"], r"argument --stop-time: 'nan' is not a finite number"),
    (["--relaxation", "3"], r"argument --relaxation: '3' must be <= 2"),
    (["--checkpoint-at", "x"], r"argument --checkpoint-at: 'x' is not a number"),
])
def test_arguments_refused_by_their_type(aerofmu, extra, pattern):
    refused(aerofmu, pattern, *run_pair(*extra))


def test_unusable_paths(aerofmu, tmp_path):
    a_file = tmp_path / "plain.txt"
    a_file.write_text("x")
    refused(aerofmu, r"output .*plain\.txt/r\.csv: its folder .*plain\.txt: exists and is not a folder",
            *run_pair("--output", a_file / "r.csv"))
    (tmp_path / "folder.csv").mkdir()
    refused(aerofmu, r"output .*folder\.csv: is a folder, not a file", *run_pair("--output", tmp_path / "folder.csv"))
    refused(aerofmu, r"report .*plain\.txt/r\.json: its folder .*: exists and is not a folder",
            *run_pair("--report", a_file / "r.json"))
    refused(aerofmu, r"checkpoint folder .*plain\.txt: exists and is not a folder",
            *run_pair("--checkpoint-at", "0.5", "--checkpoint-dir", a_file))
    refused(aerofmu, r"scenario|plain\.txt", *run_pair("--scenario", tmp_path))
    garbage = tmp_path / "garbage.toml"
    garbage.write_bytes(b"\xff\xfe\x00binary")
    refused(aerofmu, r"garbage\.toml: not valid TOML", *run_pair("--scenario", garbage))
    refused(aerofmu, r"nothing: no such file or folder", "run", tmp_path / "nothing")
    refused(aerofmu, r"plain\.txt: not an SSP|plain\.txt:1: not well-formed", "run", a_file)


def test_paths_are_checked_before_anything_runs(aerofmu, tmp_path, monkeypatch):
    import orchestrator.run as run_module

    def no_master(*_, **__):
        raise AssertionError("instantiated")

    monkeypatch.setattr(run_module, "Master", no_master)
    a_file = tmp_path / "plain.txt"
    a_file.write_text("x")
    refused(aerofmu, r"report", *run_pair("--output", tmp_path / "r.csv", "--report", a_file / "r.json"))
    assert not (tmp_path / "r.csv").exists()


# ---------------------------------------------------------------- damaged archives
def repack(source: bytes | str, path, edit=None, compression=zipfile.ZIP_DEFLATED) -> bytes:
    """The archive ``source`` (bytes or a path) written to ``path`` after ``edit(entries)``."""
    import io

    with zipfile.ZipFile(io.BytesIO(source) if isinstance(source, bytes) else source) as zf:
        entries = {info.filename: zf.read(info) for info in zf.infolist()}
    entries = edit(entries) if edit else entries
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression) as zf:
        for name, data in entries.items():
            zf.writestr(name, data)
    if path is not None:
        path.write_bytes(buffer.getvalue())
    return buffer.getvalue()


def with_fmu(tmp_path, edit_fmu, name="damaged.ssp", fmu_bytes=None):
    """The pair with its embedded Oscillator.fmu edited (entries, or raw bytes)."""
    def edit(entries):
        fmu = entries["resources/Oscillator.fmu"]
        entries["resources/Oscillator.fmu"] = fmu_bytes(fmu) if fmu_bytes else repack(fmu, None, edit_fmu)
        return entries
    path = tmp_path / name
    repack(PAIR, path, edit)
    return path


def patched_flags(data: bytes, local_offset: int, central_offset: int, value: int) -> bytes:
    data = bytearray(data)
    for signature, offset in ((b"PK\x03\x04", local_offset), (b"PK\x01\x02", central_offset)):
        start = 0
        while (start := data.find(signature, start)) >= 0:
            data[start + offset:start + offset + 2] = struct.pack("<H", value)
            start += 4
    return bytes(data)


@pytest.mark.usefixtures("ssp_archives")
def test_a_bad_crc_in_the_ssp(aerofmu, tmp_path):
    path = tmp_path / "crc.ssp"
    data = repack(PAIR, None, compression=zipfile.ZIP_STORED)
    path.write_bytes(data.replace(b'name="oscillator_pair"', b'name="oscillator_pbir"', 1))
    refused(aerofmu, r"crc\.ssp: unsafe or unreadable archive: entry 'SystemStructure\.ssd' is damaged "
                     r"\(Bad CRC-32", "run", path)


@pytest.mark.usefixtures("ssp_archives")
def test_unsupported_compression_and_encryption_in_the_ssp(aerofmu, tmp_path):
    stored = repack(PAIR, None, compression=zipfile.ZIP_STORED)
    (tmp_path / "ppmd.ssp").write_bytes(patched_flags(stored, 8, 10, 98))
    refused(aerofmu, r"ppmd\.ssp: .*entry 'SystemStructure\.ssd' uses compression method 98",
            "run", tmp_path / "ppmd.ssp")
    (tmp_path / "secret.ssp").write_bytes(patched_flags(stored, 6, 8, 1))
    refused(aerofmu, r"secret\.ssp: .*entry 'SystemStructure\.ssd' is encrypted", "run", tmp_path / "secret.ssp")


@pytest.mark.usefixtures("ssp_archives")
def test_a_file_folder_clash_and_a_too_long_name_in_the_ssp(aerofmu, tmp_path):
    repack(PAIR, tmp_path / "clash.ssp", lambda e: {**e, "resources/Oscillator.fmu/x": b"x"})
    refused(aerofmu, r"clash\.ssp: .*entry 'resources/Oscillator\.fmu' is both a file and a folder",
            "run", tmp_path / "clash.ssp")
    repack(PAIR, tmp_path / "long.ssp", lambda e: {**e, "resources/" + "n" * 300: b"x"})
    refused(aerofmu, r"long\.ssp: .*has a name longer than 255 bytes", "run", tmp_path / "long.ssp")


def test_unsafe_entries_inside_an_embedded_fmu(aerofmu, tmp_path):
    path = with_fmu(tmp_path, lambda e: {**e, "resources/../../../evil.py": b"import os"})
    err = refused(aerofmu, r"<ssd:Component> 'a': not a safe FMU archive: Oscillator\.fmu: entry "
                           r"'resources/\.\./\.\./\.\./evil\.py' would be written outside", "run", path)
    assert err.count("\n") == 1                                   # one message, one line
    refused(aerofmu, r"entry 'binaries/linux64/Oscillator\.so' is encrypted", "run",
            with_fmu(tmp_path, None, "enc.ssp", lambda fmu: patched_flags(fmu, 6, 8, 1)))


@pytest.mark.usefixtures("ssp_archives")
def test_a_bad_crc_inside_an_embedded_fmu_is_found_before_anything_is_instantiated(aerofmu, tmp_path,
                                                                                   monkeypatch):
    import orchestrator.run as run_module

    def stored_and_damaged(fmu: bytes) -> bytes:
        data = repack(fmu, None, compression=zipfile.ZIP_STORED)
        text = zipfile.ZipFile(PAIR).open("resources/Oscillator.fmu")
        content = zipfile.ZipFile(text).read("resources/pythonfmu/enums.py")   # stored: verbatim
        assert data.count(content) == 1
        return data.replace(content, content[:100] + bytes([content[100] ^ 1]) + content[101:], 1)

    monkeypatch.setattr(run_module, "Master", lambda *_, **__: pytest.fail("instantiated"))
    refused(aerofmu, r"component 'a': unsafe or unreadable FMU: Oscillator\.fmu: entry "
                     r"'resources/pythonfmu/enums\.py' is damaged \(Bad CRC-32",
            "run", with_fmu(tmp_path, None, "crc.ssp", stored_and_damaged))


@pytest.mark.usefixtures("ssp_archives")
def test_a_model_description_without_guid(aerofmu, tmp_path):
    def no_guid(entries):
        text = entries["modelDescription.xml"].decode()
        entries["modelDescription.xml"] = re.sub(r' guid="[^"]*"', "", text, count=1).encode()
        return entries
    path = with_fmu(tmp_path, no_guid)
    refused(aerofmu, r"'a': Oscillator\.fmu/modelDescription\.xml:2: <fmiModelDescription> has no guid",
            "run", path)
    unpacked = tmp_path / "NoGuid.fmu"
    repack(zipfile.ZipFile(path).read("resources/Oscillator.fmu"), unpacked)
    refused(aerofmu, r"NoGuid\.fmu/modelDescription\.xml:2: <fmiModelDescription> has no guid",
            "check-swap", PAIR, f"a={unpacked}")
    refused(aerofmu, r"has no guid", *run_pair("--replace", f"a={unpacked}"))


@pytest.mark.usefixtures("ssp_archives")
def test_check_swap_inspects_the_replacement_before_anything(aerofmu, tmp_path):
    evil = tmp_path / "Evil.fmu"
    repack(zipfile.ZipFile(PAIR).read("resources/Oscillator.fmu"), evil,
           lambda e: {**e, "resources/link/../../../x": b"x"})
    refused(aerofmu, r"aerofmu check-swap: not a safe FMU archive: Evil\.fmu: entry .* would be written outside",
            "check-swap", PAIR, f"a={evil}")
    refused(aerofmu, r"swap 'a' must be NAME=VALUE", "check-swap", PAIR, "a")
    # a replacement that does not exist is bad input (2), not an incompatible FMU (1)
    refused(aerofmu, r"^aerofmu check-swap: .*none\.fmu: no such FMU file$", "check-swap", PAIR,
            f"b={tmp_path / 'none.fmu'}")


# ---------------------------------------------------------------- SSD values
def ssd_variant(tmp_path, old: str, new: str):
    folder = tmp_path / "unpacked"
    shutil.rmtree(folder, ignore_errors=True)
    with zipfile.ZipFile(PAIR) as zf:
        zf.extractall(folder)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    assert old in text
    ssd.write_text(text.replace(old, new, 1))
    return folder


HINT = ('</ssd:ParameterBindings><ssd:Annotations><ssc:Annotation type="com.opensimulationplatform">'
        '<osp:StepSizeHint value="{}"/></ssc:Annotation></ssd:Annotations>')


@pytest.mark.parametrize("old, new, pattern", [
    ('baseStepSize="0.01"', 'baseStepSize="-0.01"', r"<osp:FixedStepAlgorithm>: baseStepSize='-0\.01' must be positive"),
    ('baseStepSize="0.01"', 'baseStepSize="nan"', r"baseStepSize='nan' is not a finite number"),
    ('baseStepSize="0.01"', 'baseStepSize="1e308"', r"step size 1e\+308 s is longer than the run"),
    ('baseStepSize="0.01"', 'baseStepSize="1e-320"', r"the run would take .* steps .*more than the limit of 1e\+08"),
    ("</ssd:ParameterBindings>", HINT.format("0"), r"<osp:StepSizeHint>: value='0' must be positive"),
    ("</ssd:ParameterBindings>", HINT.format("NaN"), r"<osp:StepSizeHint>: value='NaN' is not a finite number"),
    ('stopTime="1.0"', 'stopTime="-1.0"', r"<ssd:DefaultExperiment>: stopTime=-1\.0 is not after startTime=0\.0"),
    ('startTime="0.0"', 'startTime="inf"', r"startTime='inf' is not a finite number"),
    ('<ssv:Real value="1.0"/>', '<ssv:Real value="1e999"/>', r"<ssv:Parameter> 'mass'.*'1e999' is not a finite number"),
    ('<ssv:Real value="1.0"/>', '<ssv:Real value="-5"/>', r"a\.mass = -5\.0 is outside \[1e-06, None\]"),
    ('<ssv:Real value="1.0"/>', '<ssv:Integer value="2.5"/>', r"'2\.5' is not a valid int"),
    ('endConnector="velocity"/>', 'endConnector="velocity"><ssc:LinearTransformation factor="inf"/></ssd:Connection>',
     r"<ssc:LinearTransformation>.*'inf' is not a finite number"),
])
def test_bad_ssd_values(aerofmu, tmp_path, old, new, pattern):
    refused(aerofmu, pattern, "run", ssd_variant(tmp_path, old, new))


# ---------------------------------------------------------------- checkpoints
@pytest.fixture
def saved_checkpoint(aerofmu, tmp_path):
    code, out, err = aerofmu(*run_pair("--checkpoint-at", "0.5", "--checkpoint-dir", tmp_path))
    assert code == 0, err
    return tmp_path / "checkpoint_t0.5.zip"


def test_a_resume_names_what_differs(aerofmu, saved_checkpoint, tmp_path):
    code, out, err = aerofmu(*run_pair("--resume", saved_checkpoint))
    assert code == 0 and out.startswith("completed at t = 1 s"), err
    refused(aerofmu, r"checkpoint_t0\.5\.zip: the checkpoint does not belong to this run: "
                     r"parameter a\.mass = 3\.0, 1\.0 in the checkpoint; parameter b\.stiffness = 7\.0 is not "
                     r"set in the checkpoint; option algorithm = 'jacobi', 'gauss-seidel' in the checkpoint",
            *run_pair("--resume", saved_checkpoint, "--param", "a.mass=3", "--param", "b.stiffness=7",
                      "--algorithm", "jacobi"))
    refused(aerofmu, r"the checkpoint is at t = 0\.5 s, not before the stop time 0\.4 s",
            *run_pair("--resume", saved_checkpoint, "--stop-time", "0.4"))
    refused(aerofmu, r"checkpoint time\(s\) 0\.3 outside the run \(0\.5 s, 1 s\]",
            *run_pair("--resume", saved_checkpoint, "--checkpoint-at", "0.3"))


def test_a_resume_refuses_another_fmu(aerofmu, saved_checkpoint, tmp_path):
    def other_guid(entries):
        entries["modelDescription.xml"] = entries["modelDescription.xml"].replace(b'guid="{', b'guid="{0', 1)
        return entries
    other = with_fmu(tmp_path, other_guid, "other.ssp")
    refused(aerofmu, r"component 'a' runs an FMU of guid \{0([0-9a-f]+)-.*, the checkpoint's has guid \{\1-",
            "run", other, "--no-progress", "--resume", saved_checkpoint)


def damaged_checkpoint(saved, path, edit):
    repack(saved, path, edit)
    return path


@pytest.mark.parametrize("edit, pattern", [
    (lambda e: {k: v for k, v in e.items() if k != "states/b.bin"}, r"no state for component 'b' \(states/b\.bin is missing\)"),
    (lambda e: {k: v for k, v in e.items() if k != "checkpoint.json"}, r"not a checkpoint \(no checkpoint\.json\)"),
    (lambda e: {**e, "checkpoint.json": e["checkpoint.json"][:-20]}, r"checkpoint\.json is damaged"),
    (lambda e: {**e, "checkpoint.json": e["checkpoint.json"].replace(b'"time_compensation"', b'"other"')},
     r"checkpoint\.json has no master entry time_compensation"),
    (lambda e: {**e, "../x": b""}, r"entry '\.\./x' would be written outside"),
    # issue 17, item 12: everything a resume reads is checked before anything is instantiated
    (lambda e: {**e, "checkpoint.json": b"[" * 100000 + b"]" * 100000},
     r"checkpoint\.json is damaged \(nested too deeply\)"),
    (lambda e: {**e, "checkpoint.json": e["checkpoint.json"].replace(b'"time":0.5', b'"time":-5.0', 1)},
     r"the checkpoint is at t = -5 s, before the start time 0 s"),
    (lambda e: {**e, "checkpoint.json": e["checkpoint.json"].replace(b'"time":0.5', b'"time":1.5', 1)},
     r"the checkpoint is at t = 1\.5 s, not before the stop time 1 s"),
    (lambda e: {**e, "checkpoint.json": e["checkpoint.json"].replace(b'"step_size":0.01', b'"step_size":-1', 1)},
     r"checkpoint\.json: the master's step_size -1 is not positive"),
    (lambda e: {**e, "states/a.bin": b"garbage"},
     r"states/a\.bin is not the state saved for component 'a' \(FMU \{.*\}\): damaged, or another component's$"),
    (lambda e: {**e, "states/a.bin": e["states/b.bin"], "states/b.bin": e["states/a.bin"]},
     r"states/a\.bin is not the state saved for component 'a'"),
    (lambda e: {**e, "states/c.bin": e["states/a.bin"]}, r"states/c\.bin is not recorded in checkpoint\.json"),
])
def test_a_damaged_checkpoint_names_what_is_wrong(aerofmu, saved_checkpoint, tmp_path, edit, pattern, monkeypatch):
    import orchestrator.run as run_module

    def no_master(*_, **__):
        raise AssertionError("instantiated")

    path = damaged_checkpoint(saved_checkpoint, tmp_path / "damaged.zip", edit)
    monkeypatch.setattr(run_module, "Master", no_master)
    refused(aerofmu, pattern, *run_pair("--resume", path))


def test_a_checkpoint_that_is_no_zip(aerofmu, tmp_path):
    (tmp_path / "junk.zip").write_bytes(b"PK\x03\x04junk" * 10)
    refused(aerofmu, r"junk\.zip: not a readable checkpoint", *run_pair("--resume", tmp_path / "junk.zip"))


@pytest.mark.usefixtures("ssp_archives")
def test_concurrent_checkpoints_never_share_a_partial_file(monkeypatch, saved_checkpoint, tmp_path):
    import os

    partials = []
    real_replace = os.replace

    def recording_replace(source, target):
        partials.append(os.path.basename(source))
        real_replace(source, target)

    monkeypatch.setattr(checkpoint_module.os, "replace", recording_replace)
    from orchestrator.master import Master
    from orchestrator.run import load

    system = load(REPO / "ssp" / "oscillator_pair.ssp")
    masters = [Master(system), Master(system)]
    try:
        for master in masters:
            master.initialize()
            checkpoint_module.save(master, tmp_path / "same.zip")
    finally:
        for master in masters:
            master.close()
    assert len(set(partials)) == 2 and all(p.startswith(".same.zip.") and p.endswith(".partial") for p in partials)
    assert sorted(p.name for p in tmp_path.iterdir() if "partial" in p.name) == []


# ---------------------------------------------------------------- failed runs, --debug, internal errors
def test_a_failed_run_exits_1_with_the_component(aerofmu):
    code, out, err = aerofmu(*run_pair("--param", "a.fail_above=0.5"))
    assert code == 1
    assert "failed at t = " in out and "component 'a' failed in fmi2DoStep" in out


@pytest.mark.usefixtures("ssp_archives")
def test_debug_shows_the_traceback_and_an_internal_error_is_one_line(aerofmu, monkeypatch, capsys):
    import orchestrator.run as run_module

    def broken(*_, **__):
        raise RuntimeError("a bug")

    monkeypatch.setattr(run_module, "check_run", broken)
    refused(aerofmu, r"^aerofmu run: internal error, RuntimeError: a bug \(run again with --debug "
                     r"for the traceback\)\n$", *run_pair(), status=1)
    assert main(["run", str(PAIR), "--no-progress", "--debug"]) == 1   # not through the fixture
    err = capsys.readouterr().err
    assert "Traceback" in err and err.endswith("aerofmu run: internal error, RuntimeError: a bug\n")


def test_the_step_limit_is_documented():
    readme = (REPO / "orchestrator" / "README.md").read_text()
    assert f"**{preflight.MAX_STEPS:,} steps**".replace(",", " ") in readme


def test_bad_input_logs_no_traceback(aerofmu, caplog):
    with caplog.at_level(logging.DEBUG):
        refused(aerofmu, r"Real 'mass' takes a number", *run_pair("--param", "a.mass=x"))


@pytest.mark.parametrize("scenario, pattern", [
    ('[[override]]\ntarget = "a.x"\nkind = "step"\ntime = 0.1\nvalue = 1.0\n',
     r"scenario .*s\.toml: target a\.x is not a Real input of component 'a'"),
    ('[[override]]\ntarget = "a.force"\nkind = "step"\ntime = 0.1\nvalue = 1.0\n',
     r"target a\.force is connected; a scenario may only drive unconnected inputs"),
    ('[[trigger]]\nvariable = "a.nothing"\nthreshold = 0.0\naction = "stop"\n',
     r"a trigger watches a\.nothing, which is neither a Real output nor an input the scenario drives"),
    ('[[override]]\ntarget = "q.x"\nkind = "step"\ntime = 0.1\nvalue = 1.0\n', r"'q\.x' names no variable"),
    ('[[override]]\ntarget = "a.force"\nkind = "step"\ntime = "soon"\nvalue = 1.0\n',
     r"s\.toml: \[\[override\]\] 1 \(step\): key 'time': 'soon' is not a finite number"),
])
def test_scenario_names_are_checked_before_anything_runs(aerofmu, tmp_path, scenario, pattern):
    path = tmp_path / "s.toml"
    path.write_text(scenario)
    refused(aerofmu, pattern, *run_pair("--scenario", path))


def test_record_patterns_and_names_too_long(aerofmu, tmp_path):
    refused(aerofmu, r"--record: nothing matches c\.\*", *run_pair("--record", "a.*", "--record", "c.*"))
    refused(aerofmu, r"output .*r\.csv: File name too long",
            *run_pair("--output", tmp_path / ("r" * 300 + ".csv")))
    refused(aerofmu, r"File name too long", "run", tmp_path / ("s" * 300 + ".ssp"))
    refused(aerofmu, r"File name too long", *run_pair("--resume", tmp_path / ("c" * 300 + ".zip")))


def test_help_shows_no_raw_literal_quotes(capsys):
    """``--help`` of the command and of every subcommand (their descriptions are
    docstrings written in reStructuredText) reads as plain text."""
    import argparse

    commands = []
    original = argparse.ArgumentParser.parse_args

    def record(parser, args=None, namespace=None):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                commands.extend(action.choices)
        return original(parser, args, namespace)

    argparse.ArgumentParser.parse_args = record
    try:
        with pytest.raises(SystemExit):
            main(["--help"])
    finally:
        argparse.ArgumentParser.parse_args = original
    texts = [capsys.readouterr().out]
    assert "fly" in commands and "run" in commands
    for command in commands:
        with pytest.raises(SystemExit):
            main([command, "--help"])
        texts.append(capsys.readouterr().out)
    assert all(text.strip() and "``" not in text for text in texts)
    assert "aerofmu fly [FLIGHT]" in texts[commands.index("fly") + 1]


def test_a_step_multiple_with_adaptive_steps_is_refused_in_one_line_unless_single_rate(aerofmu, tmp_path):
    from orchestrator.ssp import load_system, write_ssp

    system = load_system(PAIR)
    system.components["b"].step_multiple = 2
    slow = write_ssp(system, tmp_path / "slow.ssp", embed_fmus=True)
    if system.resources is not None:
        system.resources.cleanup()
    assert load_system(slow).components["b"].step_multiple == 2
    refused(aerofmu, r"^aerofmu run: b: a step_multiple needs a fixed macro step .* not adaptive steps; "
            r"run them at one rate \(--single-rate", "run", slow, "--no-progress", "--adaptive",
            "--stop-time", "0.1")
    status, out, err = aerofmu("run", slow, "--no-progress", "--adaptive", "--single-rate",
                               "--stop-time", "0.1", "--output", tmp_path / "r.csv")
    assert status == 0, err
    status, out, err = aerofmu("run", slow, "--no-progress", "--stop-time", "0.1",
                               "--output", tmp_path / "r.csv")
    assert status == 0, err


def test_a_missing_archive_of_ssp_says_to_build_it(aerofmu):
    # the archives are build products (not checked in): a fresh clone has none yet
    refused(aerofmu, r"ssp/not_built_yet\.ssp: no such file or folder; the archives in ssp/ are build "
            r"products: run `aerofmu ssp`", "run", REPO / "ssp" / "not_built_yet.ssp")
    refused(aerofmu, r"elsewhere\.ssp: no such file or folder$", "run", REPO / "elsewhere.ssp")
