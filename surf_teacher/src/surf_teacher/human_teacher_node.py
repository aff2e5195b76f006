"""The human teacher node: translates QueryRound / RewardLearnerStatus messages and the window's signals into
LabellingSession calls, and delivers committed labels through SubmitLabels until each is acknowledged.

Threads: rospy callbacks and the two workers (rendering, delivery) never touch Qt widgets; they hand results
to the Qt thread through queued signals. The session has its own lock.
"""
import json
import os
import threading
import time

import rospy
from PyQt5.QtCore import QObject, Qt, QTimer, pyqtSignal
from PyQt5.QtTest import QTest
from std_msgs.msg import String
from surf_msgs.msg import PreferenceLabel, QueryRound, RewardLearnerProgress, RewardLearnerStatus
from surf_msgs.srv import SubmitLabels

from surf_teacher.label_journal import LabelJournal
from surf_teacher.labelling_session import CHOICE_NAMES, LabellingSession
from surf_teacher.segment_renderer import RenderError, SegmentRenderer, frame_period_of, label_window_states

PARAMS = ("teacher_id", "journal_path", "queries_topic", "learner_status_topic", "learner_progress_topic",
          "submit_service",
          "render_service", "render_width", "render_height", "camera", "show_label_window_only",
          "fallback_frame_period", "grace_period", "hold_until_round_answered", "resend_period",
          "service_timeout", "prefetch_queries", "render_retry_period", "test_hooks")

# Test hook key names (xdotool-style) -> Qt keys.
HOOK_KEYS = {"1": Qt.Key_1, "2": Qt.Key_2, "0": Qt.Key_0, "equal": Qt.Key_Equal, "Left": Qt.Key_Left,
             "Right": Qt.Key_Right, "space": Qt.Key_Space, "BackSpace": Qt.Key_Backspace, "u": Qt.Key_U,
             "p": Qt.Key_P, "bracketleft": Qt.Key_BracketLeft, "bracketright": Qt.Key_BracketRight}


def load_params():
    """Every parameter comes from config/human_teacher.yaml (loaded into ~); none has a default here."""
    params = {}
    for name in PARAMS:
        if not rospy.has_param("~" + name):
            raise KeyError("parameter ~%s is missing (load surf_teacher/config/human_teacher.yaml)" % name)
        params[name] = rospy.get_param("~" + name)
    for name in ("grace_period", "resend_period", "service_timeout", "render_retry_period"):
        if float(params[name]) < 0:
            raise ValueError("parameter ~%s must be >= 0, got %r" % (name, params[name]))
    if float(params["resend_period"]) <= 0:
        raise ValueError("parameter ~resend_period must be > 0")
    if not params["journal_path"]:
        params["journal_path"] = os.path.join(run_folder(), "human_labels.journal")
    params["journal_path"] = os.path.abspath(os.path.expanduser(params["journal_path"]))
    return params


def run_folder(topic="/surf/config", timeout=120.0):
    """The run folder named in the agent's latched resolved configuration (journal_path "")."""
    from std_msgs.msg import String as ConfigText
    import yaml
    rospy.loginfo("human_teacher: journal_path is empty: waiting for the run folder on %s", topic)
    text = rospy.wait_for_message(topic, ConfigText, timeout=timeout)
    folder = (yaml.safe_load(text.data) or {}).get("run_folder")
    if not folder:
        raise KeyError("%s names no run_folder: set ~journal_path" % topic)
    return folder


class HumanTeacherNode(QObject):
    round_arrived = pyqtSignal(object)
    learner_status_arrived = pyqtSignal(object)
    learner_progress_arrived = pyqtSignal(object)
    frames_ready = pyqtSignal(object, object, object, float)   # query id, first frames, second frames, period
    render_failed = pyqtSignal(object, str)
    delivery_report = pyqtSignal(object)                       # dict: error / refusals / sent
    hook_key = pyqtSignal(str)
    hook_screenshot = pyqtSignal(str)

    def __init__(self, params, window):
        super().__init__()
        self.p = params
        self.window = window
        self.journal = LabelJournal(params["journal_path"])
        self.session = LabellingSession(self.journal, params["teacher_id"], float(params["grace_period"]),
                                        bool(params["hold_until_round_answered"]))
        self.renderer = SegmentRenderer(params["render_service"], params["render_width"],
                                        params["render_height"], params["camera"], params["service_timeout"])
        self.frames = {}            # query id -> (first frames, second frames, period); only upcoming queries
        self.render_errors = {}     # query id -> (message, time) of the last failed render
        self.displayed = None       # query id whose clips are on screen (None: none)
        self.errors = {}            # status line: source -> message
        self.notes = []             # status line: recent non-error events
        self.learner_status = None
        self.learner_progress = None
        self.round_budget_left = None
        self.last_state = None
        self.stop = threading.Event()
        self.wake_renderer, self.wake_delivery = threading.Event(), threading.Event()

        self.round_arrived.connect(self._on_round)
        self.learner_status_arrived.connect(self._on_learner_status)
        self.learner_progress_arrived.connect(self._on_learner_progress)
        self.frames_ready.connect(self._on_frames)
        self.render_failed.connect(self._on_render_failed)
        self.delivery_report.connect(self._on_delivery_report)
        window.answer_requested.connect(self._on_answer)
        window.undo_requested.connect(self._on_undo)

        self.state_pub = rospy.Publisher("~state", String, queue_size=10, latch=True)
        self.screenshot_pub = rospy.Publisher("~screenshot_saved", String, queue_size=10)
        rospy.Subscriber(params["queries_topic"], QueryRound, self.round_arrived.emit, queue_size=10)
        rospy.Subscriber(params["learner_status_topic"], RewardLearnerStatus,
                         self.learner_status_arrived.emit, queue_size=10)
        rospy.Subscriber(params["learner_progress_topic"], RewardLearnerProgress,
                         self.learner_progress_arrived.emit, queue_size=10)
        rospy.Subscriber("~save_screenshot", String, lambda m: self.hook_screenshot.emit(m.data),
                         queue_size=10)
        self.hook_screenshot.connect(self._save_screenshot)
        if params["test_hooks"]:
            rospy.Subscriber("~test/key", String, lambda m: self.hook_key.emit(m.data), queue_size=100)
            self.hook_key.connect(self._press_key)

        self.threads = [threading.Thread(target=self._render_loop, name="render", daemon=True),
                        threading.Thread(target=self._delivery_loop, name="delivery", daemon=True)]
        for t in self.threads:
            t.start()
        self.tick = QTimer(self)
        self.tick.timeout.connect(self._on_tick)
        self.tick.start(100)
        if self.session.resumed_answers:
            self._note("resumed %d answers from %s" % (self.session.resumed_answers, self.journal.path))
        if self.journal.torn_tail_text is not None:
            self._note("journal: dropped a torn last line (%d chars)" % len(self.journal.torn_tail_text))
        self.refresh()

    def shutdown(self):
        self.stop.set()
        self.wake_renderer.set()
        self.wake_delivery.set()
        for t in self.threads:
            t.join(timeout=2.0)
        self.journal.close()

    # ---- learner input (Qt thread) ---------------------------------------------------------------------
    def _on_round(self, msg):
        queries = [(q.query_id, q) for q in msg.queries]
        new = self.session.add_round(msg.feedback_round, queries)
        self.round_budget_left = msg.budget_left
        if new:
            self._note("round %d: %d new queries" % (msg.feedback_round, new))
        self.wake_renderer.set()
        self.refresh()

    def _on_learner_progress(self, msg):
        self.learner_progress = msg
        self.refresh()

    def _progress_text(self):
        """The learner's progress inside its round, as the agent's progress line shows it (issue 22)."""
        p = self.learner_progress
        if p is None:
            return ""
        head = "  |  round %d/%d: " % (p.feedback_round + 1, p.rounds_planned)
        if p.stage == RewardLearnerProgress.STAGE_TRAINING:
            eta = "?" if p.eta_seconds != p.eta_seconds else "%.0f s" % p.eta_seconds
            return head + "training the reward model %d/%d steps, accuracy %.3f, ETA %s" % (
                p.steps_done, p.steps_planned, p.accuracy, eta)
        return head + "teacher %d/%d answered" % (p.answered, p.asked)

    def _on_learner_status(self, msg):
        self.learner_status = msg
        dropped = self.session.close_rounds_before(msg.feedback_round)
        if dropped:
            self._note("the learner closed a round: %d unanswered queries dropped" % dropped)
        self.refresh()

    # ---- the human (Qt thread) -------------------------------------------------------------------------
    def _on_answer(self, choice):
        query_id = self.session.current_query_id()
        if query_id is None:
            return
        if query_id != self.displayed:
            self.session.mark_shown(query_id, time.time())   # answered without clips (skip)
        try:
            self.session.answer(query_id, choice, time.time())
        except (OSError, ValueError) as e:
            self.errors["journal"] = "answer NOT recorded: %s" % e
        else:
            self.errors.pop("journal", None)
            self._note("query %d: %s" % (query_id, CHOICE_NAMES[choice]))
        self.wake_renderer.set()
        self.refresh()

    def _on_undo(self):
        try:
            query_id = self.session.undo()
        except OSError as e:
            self.errors["journal"] = "undo NOT recorded: %s" % e
            query_id = None
        if query_id is None:
            self._note("nothing to undo (answers are final once committed)")
        else:
            self._note("undid the answer to query %d" % query_id)
        self.refresh()

    def _on_tick(self):
        if rospy.is_shutdown():
            self.window.close()
            return
        if self.session.commit_due(time.time()):
            self.wake_delivery.set()
        self.refresh()

    # ---- rendering -------------------------------------------------------------------------------------
    def _render_loop(self):
        while not self.stop.is_set():
            self.wake_renderer.wait(timeout=0.5)
            self.wake_renderer.clear()
            wanted = self.session.upcoming_query_ids(1 + int(self.p["prefetch_queries"]))
            for query_id in wanted:
                if self.stop.is_set() or query_id in self.frames:
                    continue
                failed = self.render_errors.get(query_id)
                if failed and time.time() - failed[1] < float(self.p["render_retry_period"]):
                    continue
                query = self.session.queries[query_id]
                window_only = bool(self.p["show_label_window_only"])
                try:
                    first_states = label_window_states(query, query.first, window_only)
                    second_states = label_window_states(query, query.second, window_only)
                    first = self.renderer.render(first_states)
                    second = self.renderer.render(second_states)
                    period = frame_period_of(first_states, float(self.p["fallback_frame_period"]))
                except RenderError as e:
                    self.render_errors[query_id] = (str(e), time.time())
                    self.render_failed.emit(query_id, str(e))
                    break
                self.render_errors.pop(query_id, None)
                self.frames_ready.emit(query_id, first, second, period)

    def _on_frames(self, query_id, first, second, period):
        # Keep the frames of the queries to come and of the one an undo would bring back.
        keep = set(self.session.upcoming_query_ids(1 + int(self.p["prefetch_queries"])))
        keep.add(self.session.last_undoable())
        self.frames[query_id] = (first, second, period)
        for q in list(self.frames):
            if q not in keep:
                del self.frames[q]
        if query_id == self.session.current_query_id():
            self.errors.pop("render", None)
        self.refresh()

    def _on_render_failed(self, query_id, message):
        if query_id == self.session.current_query_id():
            self.errors["render"] = "render failed for query %d: %s (retrying every %gs)" % (
                query_id, message, float(self.p["render_retry_period"]))
        self.refresh()

    # ---- delivery --------------------------------------------------------------------------------------
    def _delivery_loop(self):
        attempts = {}
        while not self.stop.is_set():
            self.wake_delivery.wait(timeout=float(self.p["resend_period"]))
            self.wake_delivery.clear()
            answers = self.session.labels_to_send()
            if not answers:
                continue
            for a in answers:
                attempts[a.query_id] = attempts.get(a.query_id, 0) + 1
            report = {"sent": len(answers), "max_attempts": max(attempts[a.query_id] for a in answers)}
            try:
                rospy.wait_for_service(self.p["submit_service"], timeout=float(self.p["service_timeout"]))
                submit = rospy.ServiceProxy(self.p["submit_service"], SubmitLabels)
                response = submit(labels=[self._label_msg(a) for a in answers])
            except (rospy.ROSException, rospy.ServiceException) as e:
                report["error"] = "learner not reachable (%s): %s" % (self.p["submit_service"], e)
            else:
                try:
                    report["refusals"] = self.session.apply_response(
                        list(response.accepted_query_ids), list(response.refused_query_ids),
                        list(response.refused_reasons))
                except OSError as e:
                    report["error"] = "journal write failed: %s" % e
                answered = set(response.accepted_query_ids) | set(response.refused_query_ids)
                report["unanswered"] = [a.query_id for a in answers if a.query_id not in answered]
            self.delivery_report.emit(report)

    def _label_msg(self, a):
        label = PreferenceLabel()
        label.header.stamp = rospy.Time.from_sec(time.time())
        label.query_id = a.query_id
        label.feedback_round = a.feedback_round
        label.choice = a.choice
        label.teacher_kind = PreferenceLabel.TEACHER_HUMAN
        label.teacher_id = a.teacher_id
        label.shown_stamp = rospy.Time.from_sec(a.shown)
        label.answered_stamp = rospy.Time.from_sec(a.answered)
        return label

    def _on_delivery_report(self, report):
        if "error" in report:
            self.errors["learner"] = "%s; %d labels waiting, resent every %gs (attempt %d)" % (
                report["error"], report["sent"], float(self.p["resend_period"]), report["max_attempts"])
        else:
            self.errors.pop("learner", None)
        if report.get("unanswered"):
            self.errors["ack"] = "labels not acknowledged yet: queries %s (resending)" % report["unanswered"]
        elif "error" not in report:
            self.errors.pop("ack", None)
        for query_id, reason in report.get("refusals", []):
            self.errors["refused %d" % query_id] = "label for query %d REFUSED by the learner: %s" % (
                query_id, reason)
        self.refresh()

    # ---- display ---------------------------------------------------------------------------------------
    def _note(self, text):
        self.notes = (self.notes + [time.strftime("%H:%M:%S ") + text])[-3:]

    def refresh(self):
        current = self.session.current_query_id()
        player = self.window.player
        if current is None:
            player.set_message("no query waiting: the learner is training" if self.session.rounds else
                               "waiting for the learner's first query round (%s)" % self.p["queries_topic"])
            self.displayed = None
        elif current != self.displayed and current in self.frames:
            first, second, period = self.frames[current]
            player.set_clips(first, second, period)
            self.displayed = current
            self.session.mark_shown(current, time.time())
        elif current != self.displayed:
            failed = self.render_errors.get(current)
            player.set_message("render failed: %s" % failed[0] if failed
                               else "rendering query %d ..." % current)
            self.displayed = None
            self.wake_renderer.set()

        c = self.session.counts()
        w = self.window
        w.query_label.setText("query %s%s" % (
            current if current is not None else "-",
            "" if c["current_round"] is None else "  (round %d)" % c["current_round"]))
        w.counter_label.setText("this round: %d pending, %d answered  |  answered in total: %d  |  "
                                "budget left: %s" % (c["pending"], c["answered_in_open_rounds"],
                                                    c["answered_total"], self._budget_left()))
        s = self.learner_status
        w.learner_label.setText(
            "learner: no status received yet (%s)" % self.p["learner_status_topic"] if s is None else
            "learner: round %d %s, %d pending there, model v%d  |  labels: %d acknowledged, %d waiting to be "
            "sent or acknowledged, %d not yet final (undo possible), %d refused"
            % (s.feedback_round, "open" if s.round_open else "closed", s.pending_queries, s.model_version,
               c["acknowledged"], c["unacknowledged"], c["uncommitted"], c["refused"]) + self._progress_text())
        w.set_answering_enabled(self.displayed is not None, current is not None, self.session.can_undo())
        if self.errors:
            w.set_status("  |  ".join(self.errors[k] for k in sorted(self.errors)), True)
        else:
            w.set_status("  |  ".join(self.notes) or "ok", False)
        self._publish_state(current, c)

    def _budget_left(self):
        if self.learner_status is not None:
            return str(max(0, self.learner_status.budget - self.learner_status.total_feedback))
        return "?" if self.round_budget_left is None else str(self.round_budget_left)

    def _publish_state(self, current, counts):
        state = dict(counts)
        state.update({"query_id": current, "clips_shown": current is not None and self.displayed == current,
                      "errors": dict(self.errors), "budget_left": self._budget_left(),
                      "speed": self.window.player.speed(), "playing": self.window.player.playing})
        text = json.dumps(state, sort_keys=True)
        if text != self.last_state:
            self.last_state = text
            self.state_pub.publish(String(data=text))

    # ---- screenshots and test hooks --------------------------------------------------------------------
    def _save_screenshot(self, path):
        """Saves the window to `path` and each clip to `<path without .png>_first.png` / `_second.png`."""
        base = path[:-4] if path.endswith(".png") else path
        player = self.window.player
        ok = self.window.grab().save(base + ".png") and player.left.grab().save(base + "_first.png") \
            and player.right.grab().save(base + "_second.png")
        self.screenshot_pub.publish(String(data=(base + ".png") if ok else "ERROR: could not write " + base))

    def _press_key(self, name):
        if name not in HOOK_KEYS:
            rospy.logerr("test hook: unknown key %r (known: %s)", name, sorted(HOOK_KEYS))
            return
        QTest.keyClick(self.window, HOOK_KEYS[name])
