"""The journal's bookkeeping without files: which presentation indices were taken."""

from bumper_mdp.io.journal import SeenIndices


def test_seen_indices_handle_gaps_out_of_order_and_huge_indices():
    seen = SeenIndices()
    assert [seen.add(i) for i in (0, 1, 4)] == [0, 0, 2]
    assert 4 in seen and 2 not in seen and seen.missing() == 2
    assert seen.add(2) == 0 and 2 in seen  # out of order: fills its gap
    seen.add(10**15)  # one huge index does not hide the ones after it
    assert 5 not in seen and seen.add(5) == 0 and 5 in seen
    assert seen.runs == [[0, 2], [4, 5], [10**15, 10**15]]
