"""The human teacher's window: both clips, the answer buttons and keys, the counters and a status line.

The window only displays and reports key presses / clicks as signals; what they mean for the labels is decided
by the node (surf_teacher.human_teacher_node) and the session.
"""
from PyQt5.QtCore import Qt, pyqtSignal
from PyQt5.QtWidgets import QHBoxLayout, QLabel, QMainWindow, QPushButton, QVBoxLayout, QWidget

from surf_teacher.clip_player import SyncedClipPlayer
from surf_teacher.labelling_session import EQUAL, FIRST, SECOND, SKIP

# Keys -> choices. Left/1 = `first` (sigma^0, shown on the left), Right/2 = `second` (sigma^1, on the right),
# matching surf_msgs/PreferenceLabel's FIRST / SECOND.
ANSWER_KEYS = {
    Qt.Key_1: FIRST, Qt.Key_Left: FIRST,
    Qt.Key_2: SECOND, Qt.Key_Right: SECOND,
    Qt.Key_0: EQUAL, Qt.Key_Equal: EQUAL,
    Qt.Key_Space: SKIP,
}
UNDO_KEYS = (Qt.Key_Backspace, Qt.Key_U)
SHORTCUT_HELP = ("1 / Left: left (first) is better    2 / Right: right (second) is better    0 / =: equal    "
                 "Space: skip    Backspace / U / Ctrl+Z: undo    P: play/pause    [ / ]: speed    "
                 ", / .: frame")


class HumanTeacherWindow(QMainWindow):
    answer_requested = pyqtSignal(int)   # FIRST / SECOND / EQUAL / SKIP
    undo_requested = pyqtSignal()

    def __init__(self, teacher_id, title):
        super().__init__()
        self.setWindowTitle(title)
        self.player = SyncedClipPlayer("\u2190 1   LEFT = first (segment 0)",
                                       "RIGHT = second (segment 1)   2 \u2192")

        self.teacher_label = QLabel("teacher: %s (human)" % teacher_id)
        self.query_label = QLabel("no query")
        self.counter_label = QLabel("")
        self.learner_label = QLabel("learner: no status received yet")
        for w in (self.teacher_label, self.query_label, self.counter_label, self.learner_label):
            w.setStyleSheet("font-size: 13px;")
        info = QHBoxLayout()
        info.addWidget(self.teacher_label)
        info.addStretch(1)
        info.addWidget(self.query_label)
        info.addStretch(1)
        info.addWidget(self.counter_label)

        self.buttons = {}
        answers = QHBoxLayout()
        for text, choice in (("Left is better  [1 / \u2190]", FIRST), ("Equal  [0 / =]", EQUAL),
                             ("Right is better  [2 / \u2192]", SECOND), ("Skip  [Space]", SKIP)):
            b = QPushButton(text)
            b.setMinimumHeight(40)
            b.setFocusPolicy(Qt.NoFocus)
            b.clicked.connect(lambda _checked, c=choice: self.answer_requested.emit(c))
            self.buttons[choice] = b
            answers.addWidget(b, 1)
        self.undo_button = QPushButton("Undo  [Backspace]")
        self.undo_button.setMinimumHeight(40)
        self.undo_button.setFocusPolicy(Qt.NoFocus)
        self.undo_button.clicked.connect(self.undo_requested.emit)
        answers.addWidget(self.undo_button)

        self.status_label = QLabel("starting")
        self.status_label.setWordWrap(True)
        help_label = QLabel(SHORTCUT_HELP)
        help_label.setStyleSheet("color: #555; font-size: 11px;")

        layout = QVBoxLayout()
        layout.addLayout(info)
        layout.addWidget(self.learner_label)
        layout.addWidget(self.player, 1)
        layout.addLayout(answers)
        layout.addWidget(help_label)
        layout.addWidget(self.status_label)
        central = QWidget()
        central.setLayout(layout)
        self.setCentralWidget(central)
        self.setFocusPolicy(Qt.StrongFocus)
        self.resize(1100, 720)

    # ---- display ---------------------------------------------------------------------------------------
    def set_answering_enabled(self, clips_shown, query_present, undo_possible):
        for choice, b in self.buttons.items():
            # Skip needs no picture (e.g. when rendering keeps failing); a preference does.
            b.setEnabled(query_present and (clips_shown or choice == SKIP))
        self.undo_button.setEnabled(undo_possible)

    def set_status(self, text, error):
        self.status_label.setText(text)
        self.status_label.setStyleSheet("font-size: 13px; padding: 4px; color: %s; background: %s;"
                                        % (("#fff", "#b00020") if error else ("#1b5e20", "#e8f5e9")))

    # ---- keys ------------------------------------------------------------------------------------------
    def keyPressEvent(self, event):
        key, mods = event.key(), event.modifiers()
        if key == Qt.Key_Z and mods & Qt.ControlModifier or key in UNDO_KEYS:
            self.undo_requested.emit()
        elif key in ANSWER_KEYS and not event.isAutoRepeat():
            choice = ANSWER_KEYS[key]
            if self.buttons[choice].isEnabled():
                self.answer_requested.emit(choice)
        elif key == Qt.Key_P:
            self.player.toggle_play()
        elif key == Qt.Key_BracketRight:
            self.player.faster()
        elif key == Qt.Key_BracketLeft:
            self.player.slower()
        elif key == Qt.Key_Period:
            self.player.step_frames(1)
        elif key == Qt.Key_Comma:
            self.player.step_frames(-1)
        else:
            super().keyPressEvent(event)
