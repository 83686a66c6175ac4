"""Reading a user's YAML (sweeps and materials): hostile files end in one DustError naming the file,
quickly; scientific notation without a dot is a number; repeated keys are refused."""

from __future__ import annotations

import time

import pytest

from dustcampaign.errors import DustError
from dustcampaign.io.yamlfile import read_yaml
from dustcampaign.model.materials import load_material
from dustcampaign.workflow.sweep import load_sweep

SWEEP = "name: t\naxes:\n  n_grains: [12]\n  velocity: [5.0]\n"


def billion_laughs() -> str:
    lines = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for prev, cur in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def refused_quickly(load, path, match):
    start = time.monotonic()
    with pytest.raises(DustError, match=match) as info:
        load(path)
    assert time.monotonic() - start < 2.0
    assert str(path) in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("load", [load_sweep, load_material])
def test_a_10_mb_file_is_refused_within_2_s(tmp_path, load):
    path = tmp_path / "big.yaml"
    path.write_text(SWEEP + "# " + "x" * (10 * 2**20) + "\n")
    refused_quickly(load, path, "larger than 1 MiB")


@pytest.mark.parametrize("load", [load_sweep, load_material])
def test_an_alias_bomb_is_refused_within_2_s(tmp_path, load):
    path = tmp_path / "bomb.yaml"
    path.write_text(SWEEP + billion_laughs())
    refused_quickly(load, path, "aliases are expanded")


def test_an_alias_that_holds_itself_is_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("a: &x [1, *x]\n")
    refused_quickly(lambda p: read_yaml(p, "sweep"), path, "line 1: an alias refers to the node that holds it")


@pytest.mark.parametrize("load", [load_sweep, load_material])
def test_a_binary_file_is_refused(tmp_path, load):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)))
    refused_quickly(load, path, "a binary file")


@pytest.mark.parametrize("load", [load_sweep, load_material])
def test_text_that_is_not_utf8_is_refused(tmp_path, load):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: Umstätter\n".encode("latin-1"))
    refused_quickly(load, path, r"not UTF-8 text \(byte 0xe4 at offset 10\)")


def test_a_key_given_twice_is_refused_with_both_lines(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text(SWEEP + "numerics:\n  timestep: 50.0e-12\n  duration: 1.0e-6\n  timestep: 25.0e-12\n")
    refused_quickly(load_sweep, path, "line 8: key 'timestep' given twice \\(first on line 6\\)")


def test_merge_keys_are_not_repeats(tmp_path):
    path = tmp_path / "merge.yaml"
    path.write_text("base: &b {x: 1, y: 2}\nuse:\n  <<: *b\n  x: 3\n")
    assert read_yaml(path, "sweep")[1]["use"] == {"x": 3, "y": 2}


def test_scientific_notation_is_a_number_and_quotes_keep_a_string(tmp_path):
    path = tmp_path / "numbers.yaml"
    path.write_text('a: [50e-12, 5e9, 1.0e6, 1.5, .5e3, 7, "50", true]\n')
    assert read_yaml(path, "sweep")[1]["a"] == [50e-12, 5e9, 1e6, 1.5, 500.0, 7, "50", True]


def test_broken_yaml_is_one_line_with_its_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("a: [1, 2\nb: 3\n")
    refused_quickly(lambda p: read_yaml(p, "sweep"), path, "broken.yaml:line 2: not valid YAML")
