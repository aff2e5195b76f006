"""What a human teacher has been asked and has answered: no ROS, no Qt, so it can be tested on its own.

The session holds the queries of the rounds received (in round order, queries in the learner's order), the
answers given, and their delivery state. The lifecycle of one answer:

  answered (journaled, may be undone) -> committed (journaled, final, sent) -> acknowledged or refused

When answers are committed (the choice documented in docs/human_teacher.md): the learner refuses a different
answer to a label it already stored, so an answer is only sent once undo is no longer possible. With
`hold_until_round_answered` an answer waits until every query of its round is answered; in both modes the last
answer of a round must be `grace_period` seconds old, so the last key press can still be undone.
"""
import threading
from collections import OrderedDict

from surf_teacher import label_journal as lj

FIRST, SECOND, EQUAL, SKIP = 0, 1, 2, 3   # = surf_msgs/PreferenceLabel constants (checked by the tests)
CHOICE_NAMES = {FIRST: "first", SECOND: "second", EQUAL: "equal", SKIP: "skip"}


class Answer:
    def __init__(self, query_id, feedback_round, choice, teacher_id, shown, answered):
        self.query_id = query_id
        self.feedback_round = feedback_round
        self.choice = choice
        self.teacher_id = teacher_id
        self.shown = shown          # wall-clock seconds
        self.answered = answered
        self.committed = False
        self.acknowledged = False
        self.refused_reason = None

    @property
    def in_flight(self):
        return self.committed and not self.acknowledged and self.refused_reason is None


class LabellingSession:
    def __init__(self, journal, teacher_id, grace_period, hold_until_round_answered):
        if grace_period < 0:
            raise ValueError("grace_period must be >= 0, got %r" % (grace_period,))
        self.journal = journal
        self.teacher_id = teacher_id
        self.grace_period = float(grace_period)
        self.hold_until_round_answered = bool(hold_until_round_answered)
        self.lock = threading.RLock()
        self.rounds = OrderedDict()     # feedback_round -> [query_id, ...]
        self.queries = {}               # query_id -> opaque query object (e.g. a SegmentPairQuery)
        self.answers = {}               # query_id -> Answer (current answer; undone ones removed)
        self.undo_stack = []            # query ids answered and not committed, oldest first
        self.shown = {}                 # query_id -> when it was first shown in this process
        self.first_open_round = 0       # the learner has closed every round before this one
        self.resumed_answers = 0
        self._replay(journal.records)

    # ---- input from the learner ------------------------------------------------------------------------
    def add_round(self, feedback_round, queries):
        """Adds the queries of a round not seen before; returns how many were new. `queries` are
        (query_id, query) pairs. A round already known (latched re-delivery, restart) is merged by id."""
        with self.lock:
            ids = self.rounds.setdefault(feedback_round, [])
            new = 0
            for query_id, query in queries:
                if query_id in self.queries:
                    continue
                self.queries[query_id] = query
                ids.append(query_id)
                new += 1
            self.rounds = OrderedDict(sorted(self.rounds.items()))
            return new

    def close_rounds_before(self, feedback_round):
        """The learner's open (or next) round is `feedback_round`: every earlier round is closed, and its
        unanswered queries are no longer offered. Returns the number of unanswered queries dropped."""
        with self.lock:
            if feedback_round <= self.first_open_round:
                return 0
            dropped = sum(1 for r, ids in self.rounds.items()
                          if self.first_open_round <= r < feedback_round
                          for q in ids if q not in self.answers)
            self.first_open_round = feedback_round
            return dropped

    def is_closed(self, feedback_round):
        return feedback_round < self.first_open_round

    # ---- the human's actions ---------------------------------------------------------------------------
    def current_query_id(self):
        """The first unanswered query of the oldest open round, or None."""
        with self.lock:
            for r, ids in self.rounds.items():
                if self.is_closed(r):
                    continue
                for q in ids:
                    if q not in self.answers:
                        return q
            return None

    def upcoming_query_ids(self, count):
        """The current query and the next ones the human will see (for prefetching their frames)."""
        with self.lock:
            out = []
            for r, ids in self.rounds.items():
                if self.is_closed(r):
                    continue
                out.extend(q for q in ids if q not in self.answers)
            return out[:count]

    def mark_shown(self, query_id, now):
        with self.lock:
            self.shown.setdefault(query_id, now)

    def answer(self, query_id, choice, now):
        with self.lock:
            if choice not in CHOICE_NAMES:
                raise ValueError("unknown choice %r" % (choice,))
            if query_id not in self.queries:
                raise ValueError("unknown query id %r" % (query_id,))
            if query_id in self.answers:
                raise ValueError("query %d is already answered (undo it first)" % query_id)
            feedback_round = self._round_of(query_id)
            record = {"type": lj.ANSWER, "query_id": query_id, "feedback_round": feedback_round,
                      "choice": choice, "teacher_id": self.teacher_id,
                      "shown": self.shown.get(query_id, now), "answered": now}
            self.journal.append(record)   # journaled before anything else can see it
            self._apply(record)

    def can_undo(self):
        with self.lock:
            return bool(self.undo_stack)

    def last_undoable(self):
        """The query an undo would bring back, or None."""
        with self.lock:
            return self.undo_stack[-1] if self.undo_stack else None

    def undo(self):
        """Withdraws the last answer not yet committed; returns its query id, or None if there is none."""
        with self.lock:
            if not self.undo_stack:
                return None
            record = {"type": lj.UNDO, "query_id": self.undo_stack[-1]}
            self.journal.append(record)
            self._apply(record)
            return record["query_id"]

    # ---- delivery --------------------------------------------------------------------------------------
    def commit_due(self, now):
        """Commits the answers whose undo window is over; returns the newly committed query ids."""
        with self.lock:
            due = []
            for query_id in self.undo_stack:
                a = self.answers[query_id]
                ids = self.rounds.get(a.feedback_round)
                if self.is_closed(a.feedback_round):
                    # The learner will refuse it (closed round); sending it makes the reason visible.
                    due.append(query_id)
                    continue
                if ids is None:
                    continue   # restored from the journal; wait until the latched round arrives again
                round_answers = [self.answers[q] for q in ids if q in self.answers]
                last = max(x.answered for x in round_answers)
                if self.hold_until_round_answered:
                    if len(round_answers) == len(ids) and now - last >= self.grace_period:
                        due.append(query_id)
                elif now - a.answered >= self.grace_period:
                    due.append(query_id)
            if due:
                record = {"type": lj.COMMIT, "query_ids": due}
                self.journal.append(record)
                self._apply(record)
            return due

    def labels_to_send(self):
        """Committed answers not yet acknowledged or refused (each one sent until the learner answers)."""
        with self.lock:
            return [a for a in self.answers.values() if a.in_flight]

    def apply_response(self, accepted_ids, refused_ids, refused_reasons):
        """Records the learner's answer to a SubmitLabels call; returns the refusals as (id, reason)."""
        with self.lock:
            accepted = [q for q in accepted_ids if q in self.answers and not self.answers[q].acknowledged]
            if accepted:
                record = {"type": lj.ACK, "query_ids": list(accepted)}
                self.journal.append(record)
                self._apply(record)
            refusals = []
            for i, q in enumerate(refused_ids):
                reason = refused_reasons[i] if i < len(refused_reasons) else "(no reason given)"
                if q in self.answers and self.answers[q].refused_reason is None:
                    record = {"type": lj.REFUSED, "query_id": q, "reason": reason}
                    self.journal.append(record)
                    self._apply(record)
                    refusals.append((q, reason))
            return refusals

    # ---- counters for the display ----------------------------------------------------------------------
    def counts(self):
        with self.lock:
            open_rounds = [r for r in self.rounds if not self.is_closed(r)]
            pending = sum(1 for r in open_rounds for q in self.rounds[r] if q not in self.answers)
            answered_open = sum(1 for r in open_rounds for q in self.rounds[r] if q in self.answers)
            return {
                "rounds_open": len(open_rounds),
                "current_round": open_rounds[0] if open_rounds else None,
                "pending": pending,
                "answered_in_open_rounds": answered_open,
                "answered_total": len(self.answers),
                "uncommitted": len(self.undo_stack),
                "unacknowledged": sum(1 for a in self.answers.values() if a.in_flight),
                "acknowledged": sum(1 for a in self.answers.values() if a.acknowledged),
                "refused": sum(1 for a in self.answers.values() if a.refused_reason is not None),
            }

    # ---- internals -------------------------------------------------------------------------------------
    def _round_of(self, query_id):
        for r, ids in self.rounds.items():
            if query_id in ids:
                return r
        raise ValueError("query %d belongs to no round" % query_id)

    def _replay(self, records):
        for record in records:
            self._apply(record, replaying=True)
        self.resumed_answers = len(self.answers)

    def _apply(self, record, replaying=False):
        kind = record["type"]
        if kind == lj.ANSWER:
            q = record["query_id"]
            self.answers[q] = Answer(q, record["feedback_round"], record["choice"], record["teacher_id"],
                                     record["shown"], record["answered"])
            if q in self.undo_stack:
                self.undo_stack.remove(q)
            self.undo_stack.append(q)
        elif kind == lj.UNDO:
            q = record["query_id"]
            a = self.answers.get(q)
            if a is not None and not a.committed:
                del self.answers[q]
                if q in self.undo_stack:
                    self.undo_stack.remove(q)
        elif kind == lj.COMMIT:
            for q in record["query_ids"]:
                if q in self.answers:
                    self.answers[q].committed = True
                if q in self.undo_stack:
                    self.undo_stack.remove(q)
        elif kind == lj.ACK:
            for q in record["query_ids"]:
                if q in self.answers:
                    self.answers[q].acknowledged = True
        elif kind == lj.REFUSED:
            q = record["query_id"]
            if q in self.answers:
                self.answers[q].refused_reason = record["reason"]
