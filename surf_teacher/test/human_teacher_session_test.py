#!/usr/bin/python3
"""Unit tests of the human teacher's journal and labelling session (no Qt, no window)."""
import json
import os
import shutil
import tempfile
import unittest

from surf_msgs.msg import PreferenceLabel

from surf_teacher import label_journal as lj
from surf_teacher.labelling_session import EQUAL, FIRST, SECOND, SKIP, LabellingSession


OPEN_JOURNALS = []


def make_session(path, grace=2.0, hold=True):
    journal = lj.LabelJournal(path)
    OPEN_JOURNALS.append(journal)
    return LabellingSession(journal, "tester", grace, hold)


def close_journals():
    while OPEN_JOURNALS:
        OPEN_JOURNALS.pop().close()


class JournalTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="surf_journal_")
        self.path = os.path.join(self.dir, "sub", "labels.journal")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_records_survive_reopening_one_json_object_per_line(self):
        j = lj.LabelJournal(self.path)
        j.append({"type": lj.UNDO, "query_id": 4})
        j.append({"type": lj.ACK, "query_ids": [1, 2]})
        j.close()
        with open(self.path) as f:
            lines = f.read().splitlines()
        self.assertEqual([json.loads(x)["type"] for x in lines], [lj.UNDO, lj.ACK])
        self.assertEqual(lj.LabelJournal(self.path).records[1]["query_ids"], [1, 2])

    def test_a_torn_last_line_is_dropped_and_the_next_record_starts_cleanly(self):
        j = lj.LabelJournal(self.path)
        j.append({"type": lj.ACK, "query_ids": [7]})
        j.close()
        with open(self.path, "a") as f:
            f.write('{"type":"ack","query_i')
        j = lj.LabelJournal(self.path)
        self.assertEqual(len(j.records), 1)
        self.assertIsNotNone(j.torn_tail_text)
        j.append({"type": lj.ACK, "query_ids": [8]})
        j.close()
        self.assertEqual([r["query_ids"] for r in lj.LabelJournal(self.path).records], [[7], [8]])

    def test_a_corrupt_line_in_the_middle_is_an_error_naming_the_line(self):
        os.makedirs(os.path.dirname(self.path))
        with open(self.path, "w") as f:
            f.write('{"type":"ack","query_ids":[1]}\nnot json\n{"type":"ack","query_ids":[2]}\n')
        with self.assertRaisesRegex(lj.JournalError, "line 2"):
            lj.LabelJournal(self.path)

    def test_unknown_record_types_and_an_empty_path_are_refused(self):
        j = lj.LabelJournal(self.path)
        with self.assertRaisesRegex(lj.JournalError, "unknown journal record type"):
            j.append({"type": "bogus"})
        with self.assertRaisesRegex(lj.JournalError, "empty"):
            lj.LabelJournal("")


class SessionTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="surf_session_")
        self.path = os.path.join(self.dir, "labels.journal")

    def tearDown(self):
        close_journals()
        shutil.rmtree(self.dir)

    def test_choice_constants_match_the_message(self):
        self.assertEqual((FIRST, SECOND, EQUAL, SKIP), (PreferenceLabel.FIRST, PreferenceLabel.SECOND,
                                                        PreferenceLabel.EQUAL, PreferenceLabel.SKIP))

    def test_queries_are_offered_in_round_order_and_merged_by_id(self):
        s = make_session(self.path)
        self.assertEqual(s.add_round(1, [(20, "c"), (21, "d")]), 2)
        self.assertEqual(s.add_round(0, [(10, "a"), (11, "b")]), 2)
        self.assertEqual(s.add_round(0, [(10, "a"), (11, "b")]), 0)   # latched re-delivery
        self.assertEqual(s.upcoming_query_ids(10), [10, 11, 20, 21])
        s.answer(10, FIRST, 100.0)
        self.assertEqual(s.current_query_id(), 11)
        with self.assertRaisesRegex(ValueError, "already answered"):
            s.answer(10, SECOND, 101.0)
        with self.assertRaisesRegex(ValueError, "unknown query"):
            s.answer(99, SECOND, 101.0)
        with self.assertRaisesRegex(ValueError, "unknown choice"):
            s.answer(11, 7, 101.0)

    def test_undo_withdraws_the_last_uncommitted_answer_only(self):
        s = make_session(self.path, grace=2.0)
        s.add_round(0, [(1, None), (2, None)])
        s.answer(1, FIRST, 10.0)
        s.answer(2, SECOND, 11.0)
        self.assertEqual(s.undo(), 2)
        self.assertEqual(s.current_query_id(), 2)
        s.answer(2, EQUAL, 12.0)
        self.assertEqual(s.commit_due(13.0), [])          # inside the grace period
        self.assertEqual(sorted(s.commit_due(14.0)), [1, 2])
        self.assertIsNone(s.undo())                       # committed answers are final
        self.assertEqual(s.answers[2].choice, EQUAL)

    def test_hold_mode_sends_nothing_until_the_round_is_answered(self):
        s = make_session(self.path, grace=0.5, hold=True)
        s.add_round(0, [(1, None), (2, None)])
        s.answer(1, FIRST, 10.0)
        self.assertEqual(s.commit_due(100.0), [])
        s.answer(2, SKIP, 100.0)
        self.assertEqual(s.commit_due(100.2), [])
        self.assertEqual(sorted(s.commit_due(100.5)), [1, 2])
        self.assertEqual(sorted(a.query_id for a in s.labels_to_send()), [1, 2])

    def test_without_hold_each_answer_goes_after_its_grace_period(self):
        s = make_session(self.path, grace=1.0, hold=False)
        s.add_round(0, [(1, None), (2, None)])
        s.answer(1, FIRST, 10.0)
        self.assertEqual(s.commit_due(11.0), [1])
        s.answer(2, SECOND, 11.5)
        self.assertEqual(s.commit_due(12.0), [])
        self.assertEqual(s.commit_due(12.5), [2])

    def test_acknowledged_and_refused_labels_stop_being_sent(self):
        s = make_session(self.path, grace=0.0)
        s.add_round(0, [(1, None), (2, None), (3, None)])
        for q in (1, 2, 3):
            s.answer(q, SECOND, 5.0)
        s.commit_due(5.0)
        refusals = s.apply_response([1], [2], ["closed round"])
        self.assertEqual(refusals, [(2, "closed round")])
        self.assertEqual([a.query_id for a in s.labels_to_send()], [3])   # neither: resent
        c = s.counts()
        self.assertEqual((c["acknowledged"], c["refused"], c["unacknowledged"]), (1, 1, 1))

    def test_a_restart_resumes_answers_commits_and_acks_from_the_journal(self):
        s = make_session(self.path, grace=0.0)
        s.add_round(3, [(1, None), (2, None), (3, None), (4, None)])
        s.answer(1, FIRST, 5.0)
        s.answer(2, SECOND, 6.0)
        s.answer(3, EQUAL, 7.0)
        s.undo()
        s.journal.close()
        # Restart before anything was sent: the answers come back, still undoable, not yet sendable.
        s = make_session(self.path, grace=0.0)
        self.assertEqual(s.resumed_answers, 2)
        self.assertEqual(s.commit_due(50.0), [])          # its round has not arrived again yet
        s.add_round(3, [(1, None), (2, None), (3, None), (4, None)])
        self.assertEqual(s.current_query_id(), 3)
        self.assertEqual(s.counts()["pending"], 2)
        s.answer(3, SKIP, 51.0)
        s.answer(4, FIRST, 52.0)
        self.assertEqual(sorted(s.commit_due(52.0)), [1, 2, 3, 4])
        s.apply_response([1, 2], [], [])
        s.journal.close()
        # Restart after a partial acknowledgement: only the unacknowledged ones are resent, with their
        # answers.
        s = make_session(self.path, grace=0.0)
        self.assertEqual({a.query_id: a.choice for a in s.labels_to_send()}, {3: SKIP, 4: FIRST})
        self.assertEqual(s.answers[1].shown, 5.0)

    def test_a_closed_round_drops_its_unanswered_queries_and_sends_its_answers(self):
        s = make_session(self.path, grace=10.0, hold=True)
        s.add_round(0, [(1, None), (2, None)])
        s.add_round(1, [(3, None)])
        s.answer(1, FIRST, 5.0)
        self.assertEqual(s.close_rounds_before(1), 1)
        self.assertEqual(s.current_query_id(), 3)
        self.assertEqual(s.commit_due(5.0), [1])   # the learner will refuse it; the reason gets shown
        self.assertEqual(s.close_rounds_before(1), 0)

    def test_asynchronous_rounds_queue_and_each_is_sent_when_it_is_answered(self):
        s = make_session(self.path, grace=0.0, hold=True)
        s.add_round(0, [(1, None), (2, None)])
        s.answer(1, FIRST, 5.0)
        s.add_round(1, [(3, None)])        # the learner went on and asked again before round 0 was done
        self.assertEqual(s.upcoming_query_ids(5), [2, 3])
        self.assertEqual(s.counts()["rounds_open"], 2)
        s.answer(2, SECOND, 6.0)
        self.assertEqual(sorted(s.commit_due(6.0)), [1, 2])   # round 0 complete; round 1 has no answer yet
        s.answer(3, EQUAL, 7.0)
        self.assertEqual(s.commit_due(7.0), [3])

    def test_a_negative_grace_period_is_refused(self):
        with self.assertRaisesRegex(ValueError, "grace_period"):
            make_session(self.path, grace=-1.0)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_teacher", "human_teacher_session", "__main__")   # every TestCase of this file
