"""``aerofmu structure ...``: the tables and figures, and the book's matrix layouts."""

from __future__ import annotations

import argparse

import numpy as np

from fmus.structure import cli
from fmus.structure.components import load_structure
from fmus.structure.inertia import generalised_inertia, stiffness
from fmus.structure.plots import block_pattern


def run(argv, out):
    parser = argparse.ArgumentParser()
    cli.register(parser.add_subparsers())
    args = parser.parse_args(["structure", *argv, "--out", str(out)])
    return args.run(args)


def test_inertia_and_stiffness_layout_is_table_6_1():
    s = load_structure("wing_fuselage_5")    # 0 rigid body, 1 stbd wing, 2 its aileron, 3, 4 port
    owners = s.dof_owner()
    book_inertia = np.array([[1, 1, 1, 1, 1],
                             [1, 1, 1, 0, 0],
                             [1, 1, 1, 0, 0],
                             [1, 0, 0, 1, 1],
                             [1, 0, 0, 1, 1]])
    assert (block_pattern(generalised_inertia(s), owners, 5) == book_inertia).all()
    # block diagonal, nothing for the unconstrained rigid body (6.39, 6.42)
    assert (block_pattern(stiffness(s), owners, 5) == np.diag([0, 1, 1, 1, 1])).all()


def test_whole_aircraft_inertia_couples_each_branch_only_along_its_path():
    s = load_structure("aircraft_18")
    pattern = block_pattern(generalised_inertia(s), s.dof_owner(), len(s.components))
    for i in range(len(s.components)):
        for j in range(len(s.components)):
            on_path = i in s.ancestors(j) or j in s.ancestors(i)
            assert pattern[i, j] == float(on_path), (s.components[i].name, s.components[j].name)


def test_commands_print_tables_and_write_figures(tmp_path, capsys):
    assert run(["modes", "--count", "4"], tmp_path) == 0
    text = capsys.readouterr().out
    assert "1.800  symmetric wing bending" in text and "31 elastic" in text
    assert (tmp_path / "aircraft_18_modes.png").stat().st_size > 10_000
    assert run(["sparsity", "--model", "wing_fuselage_9"], tmp_path) == 0
    text = capsys.readouterr().out
    assert "  1  STBD IB WING  X  X  X  X  X  .  .  .  ." in text
    assert (tmp_path / "wing_fuselage_9_sparsity.png").exists()
    assert run(["components", "--model", "three_component"], tmp_path) == 0
    assert "total 1350.0 kg" in capsys.readouterr().out
