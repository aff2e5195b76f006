"""Two video clips played side by side in lock-step: one frame index, one timer, one scrub bar for both."""
from PyQt5.QtCore import QRect, Qt, QTimer
from PyQt5.QtGui import QColor, QFont, QPainter
from PyQt5.QtWidgets import (QComboBox, QHBoxLayout, QLabel, QPushButton, QSizePolicy, QSlider, QVBoxLayout,
                             QWidget)

SPEEDS = (0.25, 0.5, 1.0, 1.5, 2.0)


class ClipView(QWidget):
    """Shows one frame of a clip scaled to fit, or a message when there is nothing to show."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.frames = []
        self.index = 0
        self.message = "waiting for a query"
        self.setMinimumSize(240, 240)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.setFocusPolicy(Qt.NoFocus)

    def set_frames(self, frames):
        self.frames = list(frames)
        self.index = 0
        self.message = None if self.frames else "no frames"
        self.update()

    def set_message(self, text):
        self.frames = []
        self.message = text
        self.update()

    def show_frame(self, index):
        self.index = index
        self.update()

    def paintEvent(self, _event):
        painter = QPainter(self)
        painter.fillRect(self.rect(), QColor(40, 40, 40))
        if self.frames:
            image = self.frames[min(self.index, len(self.frames) - 1)]
            scaled = image.size().scaled(self.size(), Qt.KeepAspectRatio)
            target = QRect(0, 0, scaled.width(), scaled.height())
            target.moveCenter(self.rect().center())
            painter.setRenderHint(QPainter.SmoothPixmapTransform)
            painter.drawImage(target, image)
        else:
            painter.setPen(QColor(220, 220, 220))
            painter.setFont(QFont(self.font().family(), 11))
            painter.drawText(self.rect().adjusted(10, 10, -10, -10), Qt.AlignCenter | Qt.TextWordWrap,
                             self.message or "")
        painter.end()


class SyncedClipPlayer(QWidget):
    """The two clips of a query (left = `first`, right = `second`) and the playback controls."""

    def __init__(self, left_caption, right_caption, parent=None):
        super().__init__(parent)
        self.left, self.right = ClipView(), ClipView()
        self.frame_count = 0
        self.index = 0
        self.frame_period = 0.025
        self.speed_index = SPEEDS.index(1.0)
        self.timer = QTimer(self)
        self.timer.timeout.connect(self._advance)

        clips = QHBoxLayout()
        for view, caption in ((self.left, left_caption), (self.right, right_caption)):
            column = QVBoxLayout()
            label = QLabel(caption)
            label.setAlignment(Qt.AlignCenter)
            label.setStyleSheet("font-size: 15px; font-weight: bold;")
            column.addWidget(label)
            column.addWidget(view, 1)
            clips.addLayout(column, 1)

        self.play_button = QPushButton("Pause [P]")
        self.play_button.clicked.connect(self.toggle_play)
        self.speed_box = QComboBox()
        for s in SPEEDS:
            self.speed_box.addItem("%gx" % s)
        self.speed_box.setCurrentIndex(self.speed_index)
        self.speed_box.currentIndexChanged.connect(self._set_speed_index)
        self.scrub = QSlider(Qt.Horizontal)
        self.scrub.setRange(0, 0)
        self.scrub.valueChanged.connect(self._scrubbed)
        self.frame_label = QLabel("frame -/-")
        for w in (self.play_button, self.speed_box, self.scrub):
            w.setFocusPolicy(Qt.NoFocus)   # keys belong to the window's shortcuts (Space = skip)

        controls = QHBoxLayout()
        controls.addWidget(self.play_button)
        controls.addWidget(QLabel("speed [ / ]"))
        controls.addWidget(self.speed_box)
        controls.addWidget(self.scrub, 1)
        controls.addWidget(self.frame_label)

        layout = QVBoxLayout(self)
        layout.addLayout(clips, 1)
        layout.addLayout(controls)
        self.playing = True

    # ---- content ---------------------------------------------------------------------------------------
    def set_clips(self, first_frames, second_frames, frame_period):
        """Both clips loop over the same frame index; a shorter one holds its last frame."""
        self.left.set_frames(first_frames)
        self.right.set_frames(second_frames)
        self.frame_count = max(len(first_frames), len(second_frames))
        self.frame_period = frame_period if frame_period > 0 else 0.025
        self.scrub.blockSignals(True)
        self.scrub.setRange(0, max(0, self.frame_count - 1))
        self.scrub.setValue(0)
        self.scrub.blockSignals(False)
        self._show(0)
        self._restart_timer()

    def set_message(self, text):
        self.timer.stop()
        self.frame_count = 0
        self.left.set_message(text)
        self.right.set_message(text)
        self.scrub.setRange(0, 0)
        self.frame_label.setText("frame -/-")

    def has_frames(self):
        return self.frame_count > 0

    # ---- controls --------------------------------------------------------------------------------------
    def toggle_play(self):
        self.playing = not self.playing
        self.play_button.setText("Pause [P]" if self.playing else "Play [P]")
        self._restart_timer()

    def faster(self):
        self.speed_box.setCurrentIndex(min(self.speed_index + 1, len(SPEEDS) - 1))

    def slower(self):
        self.speed_box.setCurrentIndex(max(self.speed_index - 1, 0))

    def speed(self):
        return SPEEDS[self.speed_index]

    def step_frames(self, delta):
        if self.frame_count:
            self._show((self.index + delta) % self.frame_count)

    def _set_speed_index(self, i):
        self.speed_index = i
        self._restart_timer()

    def _restart_timer(self):
        self.timer.stop()
        if self.playing and self.frame_count > 1:
            self.timer.start(max(1, int(round(1000.0 * self.frame_period / SPEEDS[self.speed_index]))))

    def _advance(self):
        if self.frame_count:
            self._show((self.index + 1) % self.frame_count)

    def _scrubbed(self, value):
        if self.frame_count:
            self._show(value, from_scrub=True)

    def _show(self, index, from_scrub=False):
        self.index = index
        self.left.show_frame(index)
        self.right.show_frame(index)
        if not from_scrub:
            self.scrub.blockSignals(True)
            self.scrub.setValue(index)
            self.scrub.blockSignals(False)
        self.frame_label.setText("frame %d/%d" % (index + 1, self.frame_count))
