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


def test_the_journal_says_why_the_disk_refused_it_until_it_takes_the_lines_again(tmp_path):
    """One home for that state: the learner and the recorder each kept a copy."""
    from bumper_mdp.io.journal import Journal
    j = Journal(tmp_path / 'j.jsonl')
    assert j.refused == ''
    real = j._append

    def full(data):
        raise OSError(28, 'No space left on device')
    j._append = full
    assert j.write('{"a":1}') is not None and j.refused == 'No space left on device'
    assert j.pending and j.write_pending() is not None and j.refused
    j._append = real
    assert j.write_pending() is None and j.refused == '' and not j.pending
    assert (tmp_path / 'j.jsonl').read_text() == '{"a":1}\n'
