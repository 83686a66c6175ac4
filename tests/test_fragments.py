"""Fragments: the contact graph and its connected components against a brute-force Stoddard (1978)
and freud. Every test runs on both implementations: the native cell list (native/libdustgraph.so,
built by `make native`) and the scipy KD-tree used when it is not built."""

from __future__ import annotations

import numpy as np
import pytest

from dustcampaign.analysis.fragments import (
    contact_pairs,
    fragment_labels,
    fragment_sizes,
    fragment_summary,
    outcome_class,
    size_distribution,
)
from dustcampaign.engine import contact_graph
from dustcampaign.testing import DELTA0, R, random_cluster, two_clusters

NATIVE = contact_graph._NATIVE


@pytest.fixture(autouse=True, params=["native", "kdtree"])
def backend(request, monkeypatch):
    """Run the test on the native library, then on the KD-tree fallback."""
    if request.param == "native":
        if NATIVE is None:
            pytest.skip("native/libdustgraph.so not built (make native)")
        monkeypatch.setattr(contact_graph, "_NATIVE", NATIVE)
    else:
        monkeypatch.setattr(contact_graph, "_NATIVE", None)
    return request.param


def stoddard_bruteforce(x: np.ndarray, cut: np.ndarray | float) -> np.ndarray:
    """Stoddard's algorithm with an O(N^2) distance matrix: members of a cluster are swapped to a
    contiguous block of the particle list, which is scanned until the block stops growing."""
    n = len(x)
    d = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    cutm = np.broadcast_to(cut, (n, n))
    lst = list(range(n))
    labels = np.full(n, -1)
    start, lab = 0, 0
    while start < n:
        end = start  # block lst[start..end] is the current cluster
        j = start
        while j <= end:
            a = lst[j]
            k = end + 1
            while k < n:
                b = lst[k]
                if d[a, b] < cutm[a, b]:
                    end += 1
                    lst[end], lst[k] = lst[k], lst[end]
                k += 1
            j += 1
        for i in range(start, end + 1):
            labels[lst[i]] = lab
        lab += 1
        start = end + 1
    return labels


def partition(labels: np.ndarray) -> set[frozenset[int]]:
    groups: dict[int, list[int]] = {}
    for i, lab in enumerate(labels):
        groups.setdefault(int(lab), []).append(i)
    return {frozenset(g) for g in groups.values()}


def make_frames() -> list[np.ndarray]:
    rng = np.random.default_rng(3)
    frames = []
    x, _ = two_clusters(150, seed=5)
    frames.append(x)
    # the same frame after an "explosion": grains moved apart by random amounts
    frames.append(x * (1 + 0.03 * rng.random((len(x), 1))))
    # a dilute gas with a few chance contacts
    frames.append(rng.uniform(-8 * R, 8 * R, size=(250, 3)))
    return frames


FRAMES = make_frames()
TOL = 5e-4


@pytest.mark.parametrize("k", range(len(FRAMES)))
def test_labels_equal_bruteforce_stoddard(k):
    x = FRAMES[k]
    ours = fragment_labels(x, R, TOL)
    ref = stoddard_bruteforce(x, 2 * R * (1 + TOL))
    assert partition(ours) == partition(ref)


@pytest.mark.parametrize("k", range(len(FRAMES)))
def test_labels_equal_freud(k):
    freud = pytest.importorskip("freud")
    x = FRAMES[k]
    span = 2 * np.abs(x).max() + 10 * R
    box = freud.box.Box.cube(span)
    box.periodic = (False, False, False)
    cl = freud.cluster.Cluster()
    cl.compute((box, x), neighbors={"r_max": 2 * R * (1 + TOL)})
    assert partition(fragment_labels(x, R, TOL)) == partition(np.asarray(cl.cluster_idx))


def test_polydisperse_radius_against_bruteforce():
    rng = np.random.default_rng(1)
    x = rng.uniform(-6 * R, 6 * R, size=(200, 3))
    r = rng.uniform(0.5 * R, 1.5 * R, size=200)
    cut = (r[:, None] + r[None, :]) * (1 + TOL)
    assert partition(fragment_labels(x, r, TOL)) == partition(stoddard_bruteforce(x, cut))


def test_tolerance_counts_equilibrium_contacts_not_separated_grains():
    x = np.array([[0, 0, 0], [2 * R - DELTA0, 0, 0],  # at delta_0: connected
                  [10 * R, 0, 0], [12 * R + 2e-3 * R, 0, 0],  # separated by 2e-3 r: apart
                  [20 * R, 0, 0], [22 * R + 0.5e-3 * R, 0, 0]])  # within the 1e-3 r slack: connected
    pairs = contact_pairs(x, R)
    assert pairs.tolist() == [[0, 1], [4, 5]]
    assert contact_pairs(x, R, tol=0.0).tolist() == [[0, 1]]


def test_canonical_labels_and_sizes():
    x = np.array([[0, 0, 0], [50 * R, 0, 0], [51.9 * R, 0, 0], [53.8 * R, 0, 0], [100 * R, 0, 0], [101.9 * R, 0, 0]])
    labels = fragment_labels(x, R)
    assert labels.tolist() == [2, 0, 0, 0, 1, 1]
    assert fragment_sizes(labels).tolist() == [3, 2, 1]
    s, c = size_distribution(labels)
    assert s.tolist() == [1, 2, 3] and c.tolist() == [1, 1, 1]


def test_summary_eq16_eq17():
    labels = np.array([0] * 60 + [1] * 25 + [2] * 10 + [3] * 5)  # N = 50 per aggregate
    s = fragment_summary(labels)
    assert (s["N1"], s["N2"], s["N"]) == (60, 25, 50.0)
    assert s["X"] == pytest.approx((60 - 25) / 100)
    assert s["Ns"] == pytest.approx(1 - 85 / 100)
    assert s["n_fragments"] == 4
    assert fragment_summary(np.zeros(100, int))["X"] == pytest.approx(1.0)
    assert fragment_summary(np.arange(100))["Ns"] == pytest.approx(0.98)


def test_whole_aggregates_are_one_fragment_each():
    x, home = two_clusters(200, seed=2, gap=0.5e-6)
    labels = fragment_labels(x, R)
    assert partition(labels) == partition(home)
    s = fragment_summary(labels)
    assert (s["N1"], s["N2"], s["X"], s["Ns"]) == (200, 200, 0.0, 0.0)
    assert outcome_class(s["N1"], s["N2"], 200) == "sliding"


def test_outcome_class():
    assert outcome_class(1.6, 0.1, 1.0) == "fusion"
    assert outcome_class(0.9, 0.8, 1.0) == "sliding"
    assert outcome_class(1.2, 0.7, 1.0) == "fragmentation"
    assert outcome_class(0.3, 0.2, 1.0) == "fragmentation"


def test_empty_and_single():
    assert fragment_labels(np.empty((0, 3)), R).size == 0
    assert fragment_labels(np.zeros((1, 3)), R).tolist() == [0]
    assert contact_pairs(random_cluster(30), R).shape[1] == 2


def test_backends_find_the_same_pairs_on_a_large_frame():
    """Two 1500-grain clusters, then partly spread out, then 1e4 r apart (a box of ~1e7 cells for 3000
    grains: the sparse, hashed cell path): the native cell list and the KD-tree give the same pairs."""
    x, home = two_clusters(1500, seed=4)
    rng = np.random.default_rng(0)
    far = x + np.where(home[:, None] == 1, 1e4 * R, 0.0)
    for frame in (x, x * (1 + 0.02 * rng.random((len(x), 1))), far):
        native = contact_pairs(frame, R)
        contact_graph._NATIVE = None
        try:
            tree = contact_pairs(frame, R)
        finally:
            contact_graph._NATIVE = NATIVE
        assert native.tolist() == tree.tolist()
        assert len(native) > 0


def test_far_flung_grains_and_dense_blobs():
    """A frame spanning more cells than the 21-bit cell coordinates hold (a grain metres away), and a
    blob with more pairs than the first buffer (4 per grain): both give the brute-force pairs."""
    rng = np.random.default_rng(2)
    x = rng.uniform(-4 * R, 4 * R, size=(300, 3))
    x[0] = [5.0, 0.0, 0.0]  # 5 m away: 1.6e6 cut-offs
    ref = stoddard_bruteforce(x, 2 * R * (1 + TOL))
    assert partition(fragment_labels(x, R)) == partition(ref)
    blob = rng.uniform(0, R, size=(100, 3))  # every grain touches every other: 4950 pairs
    assert len(contact_pairs(blob, R)) == 100 * 99 // 2


def test_non_finite_positions_are_refused():
    x = random_cluster(20)
    x[3, 1] = np.nan
    with pytest.raises(ValueError):
        fragment_labels(x, R)


def test_a_broken_native_library_names_the_fix(tmp_path, monkeypatch):
    (tmp_path / "libdustgraph.so").write_bytes(b"not a shared object")
    monkeypatch.setenv("DUSTCAMPAIGN_ENGINE", str(tmp_path))
    with pytest.raises(contact_graph.DustError, match="campaign engine build"):
        contact_graph._load_native()
    (tmp_path / "libdustgraph.so").unlink()
    assert contact_graph._load_native() is None
