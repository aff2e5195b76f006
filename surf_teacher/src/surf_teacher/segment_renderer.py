"""Turns a query's simulator states into QImages through the simulator node's RenderSegment service.

Runs in a worker thread (service calls block); QImage, unlike QPixmap, may be built outside the Qt thread.
"""
import rospy
from PyQt5.QtGui import QImage
from surf_msgs.srv import RenderSegment, RenderSegmentRequest


class RenderError(RuntimeError):
    pass


def label_window_states(query, segment, window_only):
    """The states the teacher judges: [label_window_start, +label_window_steps) when set, else all."""
    states = list(segment.states)
    if window_only and query.label_window_steps > 0:
        states = states[query.label_window_start:query.label_window_start + query.label_window_steps]
    return states


def frame_period_of(states, fallback):
    """Seconds between frames from the states' simulation times (so 1x is real time)."""
    if len(states) >= 2:
        period = (states[-1].time - states[0].time) / (len(states) - 1)
        if period > 0:
            return period
    return fallback


def image_to_qimage(image):
    if image.encoding != "rgb8":
        raise RenderError("render service returned encoding %r, expected rgb8" % image.encoding)
    if image.width == 0 or image.height == 0 or image.step < 3 * image.width \
            or len(image.data) < image.step * image.height:
        raise RenderError("render service returned a malformed %dx%d image" % (image.width, image.height))
    data = bytes(image.data)
    return QImage(data, image.width, image.height, image.step, QImage.Format_RGB888).copy()


class SegmentRenderer:
    def __init__(self, service_name, width, height, camera, timeout):
        self.service_name = service_name
        self.width, self.height, self.camera = int(width), int(height), camera
        self.timeout = float(timeout)
        self._proxy = None

    def render(self, states):
        if not states:
            raise RenderError("the query carries no simulator states to render")
        if self._proxy is None:
            try:
                rospy.wait_for_service(self.service_name, timeout=self.timeout)
            except rospy.ROSException:
                raise RenderError("render service %s not available" % self.service_name)
            self._proxy = rospy.ServiceProxy(self.service_name, RenderSegment, persistent=True)
        request = RenderSegmentRequest(states=states, width=self.width, height=self.height,
                                       camera=self.camera)
        try:
            response = self._proxy(request)
        except (rospy.ServiceException, rospy.ROSException) as e:
            self._proxy = None   # reconnect next time (the simulator node may have restarted)
            raise RenderError("render service %s failed: %s" % (self.service_name, e))
        if not response.ok:
            raise RenderError("render service refused: %s" % response.error)
        if len(response.frames) != len(states):
            raise RenderError("render service returned %d frames for %d states"
                              % (len(response.frames), len(states)))
        return [image_to_qimage(f) for f in response.frames]
