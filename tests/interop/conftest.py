"""The interop test FMUs (c/body.h as FMI 1.0, 2.0 and 3.0), built with gcc once per session,
and SSD folders shaped like the files other tools write."""

from __future__ import annotations

import os
import shutil
import textwrap
from pathlib import Path

import pytest

from .body_fmu import build_body

NAMESPACES = (
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
    'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
    'xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping" '
    'xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"')


@pytest.fixture(scope="session")
def body(tmp_path_factory):
    """``body("1.0" | "2.0" | "3.0") -> Path`` of the body FMU of that FMI version."""
    if shutil.which("gcc") is None or shutil.which("nm") is None:
        pytest.fail("the interop tests compile their FMUs with gcc and nm (binutils), which are missing")
    # AEROFMU_INTEROP_FMUS: a folder to build into once and reuse (for mutation runs, which
    # start a test session per mutant); by default every session builds its own
    cache = os.environ.get("AEROFMU_INTEROP_FMUS")
    folder = Path(cache) if cache else tmp_path_factory.mktemp("interop_fmus")
    built = {v: folder / f"Body{v[0]}.fmu" for v in ("1.0", "2.0", "3.0")
             if cache and (folder / f"Body{v[0]}.fmu").is_file()}

    def get(version: str) -> Path:
        if version not in built:
            built[version] = build_body(version, folder)
        return built[version]
    return get


@pytest.fixture
def ssd_folder(tmp_path, body):
    """``make(system_xml, version="1.0", experiment="", fmus=("2.0",)) -> folder`` with
    SystemStructure.ssd and Body<n>.fmu for each FMI version in ``fmus``."""

    def make(system: str, *, version: str = "1.0", experiment: str = "", fmus=("2.0",)) -> Path:
        folder = tmp_path / "ssp"
        folder.mkdir(exist_ok=True)
        for fmi in fmus:
            shutil.copy(body(fmi), folder)
        (folder / "SystemStructure.ssd").write_text(
            f'<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<ssd:SystemStructureDescription {NAMESPACES} name="test" version="{version}">\n'
            f'{textwrap.dedent(system).strip()}\n{textwrap.dedent(experiment).strip()}\n'
            f'</ssd:SystemStructureDescription>\n')
        return folder
    return make
