"""Build the interop test FMU (c/body.h) as an FMI 1.0, 2.0 or 3.0 co-simulation FMU.

The C sources are compiled with gcc at test time (nothing is downloaded: the FMI 2.0
and 3.0 headers are the ones fmpy ships in ``fmpy/c-code``). fmpy loads every function
of its FMU1Slave/FMU2Slave/FMU3Slave class, so each one the C file does not define is
given a stub returning fmiError (never called by the master; the list is read from fmpy
and from ``nm``, so it follows fmpy's version). The model descriptions below are
written as other tools write them (FMI 1.0: variability="parameter" and
``<Implementation>``; FMI 3.0: typed variable elements and ``<ModelStructure>``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy

HERE = Path(__file__).resolve().parent
C_SOURCES = HERE / "c"
HEADERS = Path(fmpy.__file__).parent / "c-code"

GUID = {"1.0": "{b0d70001-0000-4000-8000-000000000001}", "2.0": "{b0d70002-0000-4000-8000-000000000002}",
        "3.0": "{b0d70003-0000-4000-8000-000000000003}"}

#: (name, FMI 2.0 type, value reference, causality, variability, start, unit)
VARIABLES = [
    ("x", "Real", 0, "output", "continuous", None, "m"),
    ("v", "Real", 1, "output", "continuous", None, "m/s"),
    ("x_other", "Real", 2, "input", "continuous", "0", "m"),
    ("mass", "Real", 3, "parameter", "fixed", "1", "kg"),
    ("stiffness", "Real", 4, "parameter", "fixed", "1", "N/m"),
    ("coupling", "Real", 5, "parameter", "fixed", "0", "N/m"),
    ("x0", "Real", 6, "parameter", "fixed", "0", "m"),
    ("drive", "Real", 7, "parameter", "fixed", "0", "N"),
    ("omega", "Real", 8, "calculatedParameter", "fixed", None, "rad/s"),
    ("steps", "Integer", 0, "output", "discrete", None, None),
    ("phase", "Integer", 1, "output", "discrete", None, None),
    ("period", "Integer", 2, "parameter", "fixed", "10", None),
    ("mode_seen", "Integer", 3, "output", "discrete", None, None),
    ("mode", "Enumeration", 4, "input", "discrete", "1", None),
    ("next_step", "Integer", 5, "output", "discrete", None, None),
    ("enabled", "Boolean", 0, "parameter", "fixed", "true", None),
    ("moving", "Boolean", 1, "output", "discrete", None, None),
    ("hold", "Boolean", 2, "input", "discrete", "false", None),
    ("label", "String", 0, "parameter", "fixed", "body", None),
    ("label_out", "String", 1, "output", "discrete", None, None),
    ("tag_in", "String", 2, "input", "discrete", "", None),
]
#: outputs that depend directly on inputs (the rest depend on none)
FEEDTHROUGH = {"mode_seen": ["mode"], "label_out": ["tag_in"]}
UNITS = {"m": 'm="1"', "m/s": 'm="1" s="-1"', "kg": 'kg="1"', "N/m": 'kg="1" s="-2"',
         "N": 'kg="1" m="1" s="-2"', "rad/s": 's="-1"'}


def _fmi2_description(name: str) -> str:
    rows, index = [], {}
    for k, (var, kind, vr, causality, variability, start, unit) in enumerate(VARIABLES, 1):
        index[var] = k
        attributes = f' unit="{unit}"' if unit else ""
        if kind == "Enumeration":
            attributes += ' declaredType="Mode"'
        if start is not None:
            attributes += f' start="{start}"'
        initial = ' initial="calculated"' if causality == "calculatedParameter" else ""
        rows.append(f'    <ScalarVariable name="{var}" valueReference="{vr}" causality="{causality}" '
                    f'variability="{variability}"{initial}><{kind}{attributes}/></ScalarVariable>')
    outputs = "\n".join(
        f'      <Unknown index="{index[v[0]]}" dependencies="{" ".join(str(index[d]) for d in FEEDTHROUGH.get(v[0], []))}"/>'
        for v in VARIABLES if v[3] == "output")
    initial = "\n".join(f'      <Unknown index="{index[v[0]]}"/>' for v in VARIABLES
                        if v[3] in ("output", "calculatedParameter"))
    units = "\n".join(f'    <Unit name="{u}"><BaseUnit {b}/></Unit>' for u, b in UNITS.items())
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{GUID['2.0']}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true"
                canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
{units}
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Mode"><Enumeration><Item name="free" value="1"/><Item name="pushed" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{outputs}
    </Outputs>
    <InitialUnknowns>
{initial}
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""


def _fmi1_description(name: str) -> str:
    rows = []
    for var, kind, vr, causality, variability, start, unit in VARIABLES:
        if causality == "calculatedParameter":
            continue            # FMI 1.0 has none
        attributes = f' unit="{unit}"' if unit else ""
        if kind == "Enumeration":
            attributes += ' declaredType="Mode"'
        if start is not None:
            attributes += f' start="{start}"'
        if causality == "parameter":
            causality, variability = "internal", "parameter"
        rows.append(f'    <ScalarVariable name="{var}" valueReference="{vr}" causality="{causality}" '
                    f'variability="{variability}"><{kind}{attributes}/></ScalarVariable>')
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="1.0" modelName="{name}" modelIdentifier="{name}" guid="{GUID['1.0']}"
                     numberOfContinuousStates="0" numberOfEventIndicators="0">
  <TypeDefinitions>
    <Type name="Mode"><EnumerationType><Item name="free"/><Item name="pushed"/></EnumerationType></Type>
  </TypeDefinitions>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <Implementation>
    <CoSimulation_StandAlone>
      <Capabilities canHandleVariableCommunicationStepSize="true" canHandleEvents="true"/>
    </CoSimulation_StandAlone>
  </Implementation>
</fmiModelDescription>
"""


_FMI3_ELEMENT = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String",
                 "Enumeration": "Enumeration"}


def _fmi3_description(name: str) -> str:
    rows = ['    <Float64 name="time" valueReference="999" causality="independent" variability="continuous"/>']
    for var, kind, vr, causality, variability, start, unit in VARIABLES:
        element = _FMI3_ELEMENT[kind]
        vr3 = {"Real": 0, "Integer": 100, "Enumeration": 100, "Boolean": 200, "String": 300}[kind] + vr
        attributes = f' unit="{unit}"' if unit else ""
        if kind == "Enumeration":
            attributes += ' declaredType="Mode"'
        initial = ' initial="calculated"' if causality == "calculatedParameter" else ""
        body = ""
        if start is not None and kind == "String":
            body = f'<Start value="{start}"/>'
        elif start is not None:
            attributes += f' start="{start}"'
        rows.append(f'    <{element} name="{var}" valueReference="{vr3}" causality="{causality}" '
                    f'variability="{variability}"{initial}{attributes}>{body}</{element}>')
    refs = {var: {"Real": 0, "Integer": 100, "Enumeration": 100, "Boolean": 200, "String": 300}[kind] + vr
            for var, kind, vr, *_ in VARIABLES}
    outputs = "\n".join(f'    <Output valueReference="{refs[v[0]]}" dependencies="'
                        f'{" ".join(str(refs[d]) for d in FEEDTHROUGH.get(v[0], []))}"/>'
                        for v in VARIABLES if v[3] == "output")
    initial = "\n".join(f'    <InitialUnknown valueReference="{refs[v[0]]}"/>' for v in VARIABLES
                        if v[3] in ("output", "calculatedParameter"))
    units = "\n".join(f'    <Unit name="{u}"><BaseUnit {b}/></Unit>' for u, b in UNITS.items())
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="{name}" instantiationToken="{GUID['3.0']}">
  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true"
                canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <UnitDefinitions>
{units}
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Mode"><Item name="free" value="1"/><Item name="pushed" value="2"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
{outputs}
{initial}
  </ModelStructure>
</fmiModelDescription>
"""


def _required_functions(version: str) -> list[str]:
    """The C names fmpy's slave class loads from the library."""
    from fmpy.fmi1 import FMU1Slave
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    cls, prefix = {"1.0": (FMU1Slave, "fmi1"), "2.0": (FMU2Slave, "fmi2"), "3.0": (FMU3Slave, "fmi3")}[version]
    names = [n for n in dir(cls) if n.startswith(prefix) and callable(getattr(cls, n))]
    return ["Body_fmi" + n[len("fmi1"):] for n in names] if version == "1.0" else names


def build_body(version: str, folder: Path, *, platforms: list[str] | None = None,
               defines: dict[str, str] | None = None, description: str | None = None) -> Path:
    """``folder/Body<version>.fmu`` (e.g. Body2.fmu); ``platforms``: the binaries/ folders
    to put the library in (default: this machine's); ``defines``: C macros of a variant
    (``BODY_TERMINATE_AFTER``: fmi3DoStep sets terminateSimulation from that many steps);
    ``description``: another modelDescription.xml than the one below."""
    folder = Path(folder)
    tag = version[0]
    work = folder / f"build{tag}"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    source = C_SOURCES / f"fmi{tag}.c"
    objects = [work / "body.o"]
    flags = ["-O2", "-fPIC", "-fvisibility=default", f"-I{C_SOURCES}", f"-I{HEADERS}",
             *(f"-D{name}={value}" for name, value in (defines or {}).items())]
    subprocess.run(["gcc", *flags, "-c", str(source), "-o", str(objects[0])], check=True,
                   capture_output=True, text=True)
    defined = subprocess.run(["nm", "-g", "--defined-only", str(objects[0])], check=True,
                             capture_output=True, text=True).stdout.split()
    missing = [n for n in _required_functions(version) if n not in defined]
    stubs = work / "stubs.c"
    stubs.write_text("/* fmpy loads these; the master never calls them */\n" +
                     "".join(f"int {n}(void) {{ return 3; }}\n" for n in missing))
    objects.append(work / "stubs.o")
    subprocess.run(["gcc", "-O2", "-fPIC", "-c", str(stubs), "-o", str(objects[1])], check=True)
    library = work / "Body.so"
    subprocess.run(["gcc", "-shared", "-o", str(library), *map(str, objects), "-lm"], check=True)
    if description is None:
        description = {"1.0": _fmi1_description, "2.0": _fmi2_description,
                       "3.0": _fmi3_description}[version]("Body")
    platforms = platforms if platforms is not None else [
        fmpy.platform_tuple if version == "3.0" else fmpy.platform]
    fmu = folder / f"Body{tag}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("modelDescription.xml", description)
        for platform in platforms:
            archive.write(library, f"binaries/{platform}/Body.so")
    shutil.rmtree(work, ignore_errors=True)
    return fmu


def gcc_available() -> bool:
    return shutil.which("gcc") is not None and shutil.which("nm") is not None and os.name == "posix"
