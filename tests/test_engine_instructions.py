"""benchmarks/engine_instructions.py: callgrind's functions into the parts of a step, and the count per contact-step."""

import sys

import pytest


@pytest.fixture
def counting(repo_root):
    sys.path.insert(0, str(repo_root / "benchmarks"))
    import engine_instructions

    return engine_instructions


def test_functions_are_assigned_to_their_part(counting):
    names = {
        "???:LAMMPS_NS::PairGranDust::walk() [liggghts-dust]": "neighbour walk",
        "???:void dust::resistance_pass<dust::Sliding<dust::Static<dust::ElasticReset> >, true, false>(...)": "sliding",
        "???:void dust::resistance_pass<dust::Twisting<dust::Cdt>, true, true>(...)": "twisting",
        "???:void dust::work_pass<true>(dust::Params const&, dust::ContactBlock&)": "energy channels",
        "???:LAMMPS_NS::PairGranDust::load_contacts() [liggghts-dust]": "contact bookkeeping",
        "???:LAMMPS_NS::FixNVESphere::final_integrate() [libliggghts.so.3.8.0]": "integration",
        "???:LAMMPS_NS::Neighbor::granular_bin_no_newton(LAMMPS_NS::NeighList*)": "neighbour lists and history",
        "./string/memset-vec-unaligned-erms.S:__memset_avx2_unaligned_erms [libc.so.6]": "clearing forces",
        "./elf/dl-lookup.c:do_lookup_x [ld-linux-x86-64.so.2]": counting.OTHER,
    }
    for function, part in names.items():
        assert counting.part_of(function) == part, function


def test_the_count_is_the_extra_steps_instructions_per_touching_pair(counting):
    # set-up counts the same in both runs and drops out; 100 extra steps at 40 and 60 touching pairs: 5000 contact-steps
    short = ({"set-up": 7000, "PairGranDust::walk()": 1000, "PairGranDust::gather(int, int, bool)": 500}, 40.0)
    long = ({"set-up": 7000, "PairGranDust::walk()": 11000, "PairGranDust::gather(int, int, bool)": 3000}, 60.0)
    parts = counting.per_contact_step(short, long, 100)
    assert parts["neighbour walk"] == pytest.approx(10000 / 5000)
    assert parts["gather"] == pytest.approx(2500 / 5000)
    assert parts[counting.OTHER] == 0.0 and parts["scatter"] == 0.0
