"""Append-only journal of a human teacher's answers: one JSON object per line, flushed and fsync'ed per
record.

A record is written before the action it describes has any effect outside the process (an answer before it
can be sent, a commit before the first send), so a crash at any point loses nothing that was journaled.
Only the last line may be torn (a crash in the middle of a write); it is ignored on replay. Any other bad
line is an error: the journal is the only copy of an unsent label, so it is never silently skipped.
"""
import json
import os

# Record types, in the order they usually appear for one query.
ANSWER = "answer"      # query_id, feedback_round, choice, teacher_id, shown, answered (wall-clock seconds)
UNDO = "undo"          # query_id: the last answer to it is withdrawn (only before it was committed)
COMMIT = "commit"      # query_ids: these answers are final and will be sent (no undo from here on)
ACK = "ack"            # query_ids: the learner stored these labels
REFUSED = "refused"    # query_id, reason: the learner refused this label for good

RECORD_TYPES = (ANSWER, UNDO, COMMIT, ACK, REFUSED)


class JournalError(RuntimeError):
    pass


class LabelJournal:
    def __init__(self, path):
        if not path:
            raise JournalError("journal path is empty (set ~journal_path)")
        self.path = os.path.abspath(os.path.expanduser(path))
        folder = os.path.dirname(self.path)
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as e:
            raise JournalError("cannot create the journal folder %s: %s" % (folder, e))
        self.records = self._read_existing()
        self._cut_torn_tail()
        try:
            self._file = open(self.path, "a", encoding="utf-8")
        except OSError as e:
            raise JournalError("cannot open the journal %s for appending: %s" % (self.path, e))

    def append(self, record):
        if record.get("type") not in RECORD_TYPES:
            raise JournalError("unknown journal record type: %r" % (record.get("type"),))
        line = json.dumps(record, sort_keys=True, separators=(",", ":"))
        self._file.write(line + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())
        self.records.append(record)

    def close(self):
        self._file.close()

    def _read_existing(self):
        if not os.path.exists(self.path):
            return []
        with open(self.path, "r", encoding="utf-8") as f:
            text = f.read()
        lines = text.split("\n")
        # A complete journal ends with "\n", so the last element is "" unless the last write was torn.
        self._torn_tail = lines[-1] != ""
        complete = lines[:-1]
        records = []
        for number, line in enumerate(complete, start=1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except ValueError as e:
                raise JournalError("%s line %d is not JSON (%s): %r" % (self.path, number, e, line[:80]))
            if not isinstance(record, dict) or record.get("type") not in RECORD_TYPES:
                raise JournalError("%s line %d is not a journal record: %r" % (self.path, number, line[:80]))
            records.append(record)
        if self._torn_tail:
            self.torn_tail_text = lines[-1]
        return records

    def _cut_torn_tail(self):
        """Drops a torn last line so the next record starts on a line of its own."""
        if not getattr(self, "_torn_tail", False):
            self.torn_tail_text = None
            return
        with open(self.path, "r+", encoding="utf-8") as f:
            content = f.read()
            keep = content[: content.rfind("\n") + 1] if "\n" in content else ""
            f.seek(0)
            f.write(keep)
            f.truncate()
            f.flush()
            os.fsync(f.fileno())
