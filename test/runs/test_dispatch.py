"""Dispatch bookkeeping: free/busy cells, time-out re-sends, late/duplicate/unknown results."""

from dataclasses import dataclass

import pytest

from masl_ros.runs.dispatch import BUSY_RETRY_S, Dispatcher, ResultStatus, ROOM_RETRY_S


@dataclass(frozen=True)
class Job:
    trial_id: str
    repeat: int = 0

    @property
    def key(self):
        return ('run', self.trial_id, self.repeat)


def jobs(n):
    return [Job(f'g0-c0-m{i}') for i in range(n)]


def sent(sends):
    """Return (cell, trial id) of each send."""
    return [(s.cell_id, s.attempt.trial_id) for s in sends]


def test_attempts_go_to_free_cells_only_and_the_rest_wait():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(3))
    sends = dispatcher.assign(now_s=0.0)
    assert sent(sends) == [
        ('a', 'g0-c0-m0'), ('b', 'g0-c0-m1')]
    assert dispatcher.cells == {'a': True, 'b': True}
    assert dispatcher.assign(now_s=1.0) == []


def test_a_cell_that_reports_becomes_free_and_gets_the_next_attempt():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(3))
    dispatcher.assign(0.0)
    receipt = dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    assert receipt.status is ResultStatus.NEW and receipt.attempt.trial_id == 'g0-c0-m1'
    assert dispatcher.cells == {'a': True, 'b': False}
    assert sent(dispatcher.assign(1.0)) == [
        ('b', 'g0-c0-m2')]


def test_a_timed_out_attempt_is_sent_again_to_another_free_cell():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(2))
    dispatcher.assign(0.0)
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    assert dispatcher.assign(9.9) == []
    [resend] = dispatcher.assign(10.0)
    assert (resend.cell_id, resend.attempt.trial_id, resend.n_sends) == ('b', 'g0-c0-m0', 2)


def test_with_one_cell_a_timed_out_attempt_goes_to_the_same_cell():
    dispatcher = Dispatcher(['a'], timeout_s=5.0)
    dispatcher.submit(jobs(2))
    dispatcher.assign(0.0)
    [resend] = dispatcher.assign(6.0)
    assert (resend.cell_id, resend.attempt.trial_id) == ('a', 'g0-c0-m0')


def test_a_late_result_counts_once_and_the_resent_copy_is_a_duplicate():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    dispatcher.assign(10.0)  # re-sent to b
    late = dispatcher.receive(('run', 'g0-c0-m0', 0), 'a')
    copy = dispatcher.receive(('run', 'g0-c0-m0', 0), 'b')
    assert (late.status, copy.status) == (ResultStatus.LATE, ResultStatus.DUPLICATE)
    assert late.status.counts and not copy.status.counts and copy.attempt is None
    assert dispatcher.cells == {'a': False, 'b': False} and dispatcher.n_open == 0


def test_a_result_from_a_removed_cell_counts_and_cancels_its_resend():
    dispatcher = Dispatcher(['a'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    dispatcher.remove_cell('a')  # queues the attempt to be sent again
    assert dispatcher.receive(('run', 'g0-c0-m0', 0), 'a').status is ResultStatus.LATE
    dispatcher.add_cell('c')
    assert dispatcher.assign(1.0) == []


def test_unknown_and_duplicate_results_are_recognised_and_counted():
    dispatcher = Dispatcher(['a'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    statuses = [dispatcher.receive(key, 'a').status for key in [
        ('run', 'g0-c0-m0', 0), ('run', 'g0-c0-m0', 0), ('run', 'g9-c0-m0', 0),
        ('other', 'g0-c0-m0', 0)]]
    assert statuses == [ResultStatus.NEW, ResultStatus.DUPLICATE, ResultStatus.UNKNOWN,
                        ResultStatus.UNKNOWN]
    assert dispatcher.counts == {ResultStatus.NEW: 1, ResultStatus.LATE: 0,
                                 ResultStatus.DUPLICATE: 1, ResultStatus.UNKNOWN: 2,
                                 ResultStatus.REFUSED: 0, ResultStatus.BUSY: 0}


def test_a_cell_busy_with_a_cancelled_copy_is_freed_by_its_timeout():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    dispatcher.assign(10.0)  # re-sent to b
    dispatcher.receive(('run', 'g0-c0-m0', 0), 'a')
    assert dispatcher.cells == {'a': False, 'b': True}
    assert dispatcher.assign(20.0) == []
    assert dispatcher.cells == {'a': False, 'b': False}


def test_a_removed_cells_attempt_is_sent_elsewhere():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(2))
    dispatcher.assign(0.0)
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    dispatcher.remove_cell('a')
    [send] = dispatcher.assign(1.0)
    assert (send.cell_id, send.attempt.trial_id) == ('b', 'g0-c0-m0')


def test_a_send_says_why_it_is_sent_again():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(3))
    assert {send.reason for send in dispatcher.assign(0.0)} == {''}   # first sends
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    dispatcher.remove_cell('a')
    [moved] = dispatcher.assign(1.0)
    assert (moved.attempt.trial_id, moved.reason) == ('g0-c0-m0', 'cell a left the graph')
    [timed_out] = dispatcher.assign(11.0)
    assert (timed_out.attempt.trial_id, timed_out.reason) == (
        'g0-c0-m0', 'no result from cell b in 10 s')


def test_submitting_an_attempt_twice_sends_it_once():
    dispatcher = Dispatcher(['a', 'b', 'c'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.submit(jobs(1))
    assert len(dispatcher.assign(0.0)) == 1


def test_every_attempt_gets_exactly_one_counted_result_despite_timeouts():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=3.0)
    dispatcher.submit(jobs(20))
    counted, now_s, in_flight = [], 0.0, []
    while dispatcher.n_open:
        in_flight += dispatcher.assign(now_s)
        now_s += 1.0
        # cell b answers every send after 4 s (too late), cell a after 1 s.
        due = [s for s in in_flight if now_s - s.sent_at_s >= (1.0 if s.cell_id == 'a' else 4.0)]
        for send in due:
            in_flight.remove(send)
            receipt = dispatcher.receive(send.attempt.key, send.cell_id)
            if receipt.status.counts:
                counted.append(receipt.attempt.trial_id)
    assert sorted(counted) == sorted(j.trial_id for j in jobs(20))


def test_a_silent_cell_gets_no_new_attempt_while_another_answers():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=5.0)
    dispatcher.submit(jobs(4))
    dispatcher.assign(0.0)                       # m0 -> a, m1 -> b
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    dispatcher.assign(1.0)                       # m2 -> b
    dispatcher.receive(('run', 'g0-c0-m2', 0), 'b')
    sends = dispatcher.assign(6.0)               # a timed out on m0: m0 again, to b
    assert sent(sends) == [('b', 'g0-c0-m0')]
    assert dispatcher.cells == {'a': False, 'b': True}  # a is free but silent: m3 waits
    dispatcher.receive(('run', 'g0-c0-m0', 0), 'b')
    assert [s.cell_id for s in dispatcher.assign(7.0)] == ['b']


def test_when_every_cell_is_silent_they_still_get_attempts():
    dispatcher = Dispatcher(['a'], timeout_s=5.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    assert [s.cell_id for s in dispatcher.assign(6.0)] == ['a']


def test_a_late_result_makes_a_silent_cell_eligible_again():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=5.0)
    dispatcher.submit(jobs(4))
    dispatcher.assign(0.0)                       # m0 -> a, m1 -> b
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    dispatcher.assign(1.0)                       # m2 -> b
    assert dispatcher.assign(5.5) == []          # a timed out: silent; b busy: m0 waits
    assert dispatcher.receive(('run', 'g0-c0-m0', 0), 'a').status is ResultStatus.LATE
    assert sent(dispatcher.assign(5.6)) == [
        ('a', 'g0-c0-m3')]


def test_a_non_positive_timeout_is_refused():
    with pytest.raises(ValueError, match='timeout_s must be > 0'):
        Dispatcher(['a'], timeout_s=0)


def test_a_result_from_a_cell_the_attempt_was_never_sent_to_is_refused_and_counted():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(2))
    dispatcher.assign(0.0)   # m0 to a, m1 to b
    refused = dispatcher.receive(('run', 'g0-c0-m0', 0), 'intruder')
    assert refused.status is ResultStatus.REFUSED and refused.attempt is None
    assert not refused.status.counts and 'intruder' in refused.reason
    assert dispatcher.receive(('run', 'g0-c0-m0', 0), 'b').status is ResultStatus.REFUSED
    assert dispatcher.cells == {'a': True, 'b': True} and dispatcher.n_open == 2
    assert dispatcher.receive(('run', 'g0-c0-m0', 0), 'a').status is ResultStatus.NEW
    assert dispatcher.counts[ResultStatus.REFUSED] == 2


def test_a_result_that_fails_the_callers_check_is_refused_with_its_reason():
    dispatcher = Dispatcher(['a'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    refused = dispatcher.receive(('run', 'g0-c0-m0', 0), 'a', check=lambda job: 'genes differ')
    assert refused.status is ResultStatus.REFUSED and refused.reason == 'genes differ'
    assert dispatcher.cells == {'a': True}   # still busy: its real answer is still due
    assert dispatcher.receive(('run', 'g0-c0-m0', 0), 'a',
                              check=lambda job: '').status is ResultStatus.NEW


def test_a_cell_of_depth_two_is_sent_the_next_attempt_while_it_runs_one():
    dispatcher = Dispatcher(['a'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(3))
    assert sent(dispatcher.assign(0.0)) == [('a', 'g0-c0-m0'), ('a', 'g0-c0-m1')]
    dispatcher.receive(('run', 'g0-c0-m0', 0), 'a')
    assert sent(dispatcher.assign(1.0)) == [('a', 'g0-c0-m2')]


def test_idle_cells_are_served_before_a_busy_cell_gets_a_second_attempt():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(5))
    assert sent(dispatcher.assign(0.0)) == [
        ('a', 'g0-c0-m0'), ('b', 'g0-c0-m1'), ('a', 'g0-c0-m2'), ('b', 'g0-c0-m3')]


def test_the_last_attempts_of_a_batch_wait_for_a_free_cell_instead_of_queueing_behind_one():
    dispatcher = Dispatcher(['a', 'b', 'c'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(5))
    # 3 to the idle cells; of the 2 left, fewer than one per cell: not sent ahead.
    assert [cell for cell, _ in sent(dispatcher.assign(0.0))] == ['a', 'b', 'c']
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    assert sent(dispatcher.assign(1.0)) == [('b', 'g0-c0-m3')]


def test_an_attempt_queued_behind_another_has_a_timeout_for_each():
    dispatcher = Dispatcher(['a'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(2))
    dispatcher.assign(0.0)
    dispatcher.receive(('run', 'g0-c0-m0', 0), 'a')
    assert dispatcher.assign(19.9) == []   # m1 was sent to wait behind m0: 2 x 10 s
    [resend] = dispatcher.assign(20.0)
    assert (resend.cell_id, resend.attempt.trial_id, resend.n_sends) == ('a', 'g0-c0-m1', 2)


def test_a_cell_that_times_out_gives_up_every_attempt_it_holds_in_order():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(5))
    dispatcher.assign(0.0)   # a: m0, m2; b: m1, m3; m4 waits
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    dispatcher.receive(('run', 'g0-c0-m3', 0), 'b')
    sends = dispatcher.assign(10.0)
    assert sent(sends) == [('b', 'g0-c0-m0'), ('b', 'g0-c0-m2')]
    assert [send.reason for send in sends] == ['no result from cell a in 10 s'] * 2


def test_a_cell_that_leaves_gives_up_every_attempt_it_holds():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(5))
    dispatcher.assign(0.0)   # a: m0, m2; b: m1, m3; m4 waits
    dispatcher.remove_cell('a')
    dispatcher.receive(('run', 'g0-c0-m1', 0), 'b')
    dispatcher.receive(('run', 'g0-c0-m3', 0), 'b')
    assert sent(dispatcher.assign(1.0)) == [('b', 'g0-c0-m0'), ('b', 'g0-c0-m2')]


def test_a_depth_below_one_is_refused():
    with pytest.raises(ValueError, match='depth must be an integer >= 1'):
        Dispatcher(['a'], depth=0)


def test_an_attempt_handed_back_unrun_is_sent_again_first_when_the_cell_has_room():
    dispatcher = Dispatcher(['a'], timeout_s=10.0, depth=3)
    dispatcher.submit(jobs(4))
    dispatcher.assign(0.0)   # a: m0 (running), m1 (waiting), m2 (no room: handed back)
    receipt = dispatcher.hand_back(('run', 'g0-c0-m2', 0), 'a', 0.1, 'cell a queue full')
    assert receipt.status is ResultStatus.BUSY and not receipt.status.counts
    assert dispatcher.assign(0.2) == []   # a holds 2, all it has room for
    dispatcher.receive(('run', 'g0-c0-m0', 0), 'a')
    [resend] = dispatcher.assign(0.3)
    assert (resend.attempt.trial_id, resend.n_sends, resend.reason) == (
        'g0-c0-m2', 2, 'cell a queue full')
    assert dispatcher.n_open == 3 and dispatcher.counts[ResultStatus.BUSY] == 1


def test_a_cell_full_of_other_callers_attempts_waits_before_it_is_sent_again():
    dispatcher = Dispatcher(['a'], timeout_s=10.0, depth=2)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    dispatcher.hand_back(('run', 'g0-c0-m0', 0), 'a', 1.0, 'cell a queue full')
    assert dispatcher.assign(1.0 + BUSY_RETRY_S / 2) == []
    assert sent(dispatcher.assign(1.0 + BUSY_RETRY_S)) == [('a', 'g0-c0-m0')]


def test_a_hand_back_from_a_cell_the_attempt_was_never_sent_to_is_refused():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=10.0)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)
    receipt = dispatcher.hand_back(('run', 'g0-c0-m0', 0), 'b', 0.1, 'full')
    assert receipt.status is ResultStatus.REFUSED and 'never sent to cell' in receipt.reason
    assert dispatcher.assign(0.2) == [] and dispatcher.cells == {'a': True, 'b': False}


def test_a_cell_that_had_no_room_is_sent_the_full_depth_again_after_room_retry_s():
    dispatcher = Dispatcher(['a'], timeout_s=100.0, depth=3)
    dispatcher.submit(jobs(4))
    dispatcher.assign(0.0)   # a: m0, m1, m2
    dispatcher.hand_back(('run', 'g0-c0-m2', 0), 'a', 0.0, 'cell a queue full')
    dispatcher.receive(('run', 'g0-c0-m0', 0), 'a')
    assert sent(dispatcher.assign(1.0)) == [('a', 'g0-c0-m2')]   # back to the 2 it had room for
    assert dispatcher.assign(ROOM_RETRY_S - 0.1) == []
    assert sent(dispatcher.assign(ROOM_RETRY_S)) == [('a', 'g0-c0-m3')]


def test_a_hand_back_of_an_attempt_already_answered_elsewhere_frees_the_cell():
    dispatcher = Dispatcher(['a', 'b'], timeout_s=1.0, depth=2)
    dispatcher.submit(jobs(1))
    dispatcher.assign(0.0)                     # a: m0
    [resend] = dispatcher.assign(1.0)          # no result from a in 1 s: b: m0
    assert dispatcher.receive(('run', 'g0-c0-m0', 0), 'a').status is ResultStatus.LATE
    receipt = dispatcher.hand_back(('run', 'g0-c0-m0', 0), 'b', 1.1, 'cell b queue full')
    assert receipt.status is ResultStatus.DUPLICATE
    assert dispatcher.cells == {'a': False, 'b': False}   # b holds no ghost to time out on
    dispatcher.submit([Job('g0-c0-m1'), Job('g0-c0-m2')])
    assert sorted(cell for cell, _ in sent(dispatcher.assign(5.0))) == ['a', 'b']
