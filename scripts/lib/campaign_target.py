"""The campaign's target line of scripts/bench e2e (issue 18 item 5): the best preference learner's mean return
at the last step against a bar and against a base method plus a margin, judged over the methods with all their
seeds once there are such."""
import numpy as np


def report(last_step, target, finals):
    """The issue's target on the last step's mean return: the best method learning from preferences (not sac,
    which has the true reward) against target["at_least"] and against target["over"] + target["margin"];
    finals = {method: [final value per seed]}. Once some methods have target["seeds"] seeds (and the base has),
    the best is chosen among those, and a higher mean over fewer seeds is named but not counted."""
    learners = {m: v for m, v in finals.items() if m != "sac" and v}
    if not learners:
        return
    base = finals.get(target["over"], [])
    complete = {m: v for m, v in learners.items() if len(v) >= target["seeds"]}
    judged = complete if complete and len(base) >= target["seeds"] else learners
    best = max(judged, key=lambda m: np.mean(judged[m]))
    mean, n = float(np.mean(judged[best])), len(judged[best])
    line = "\ntarget at %dk (issue 18): best learner %s %.0f over %d seed%s: >= %.0f %s" % (
        last_step // 1000, best, mean, n, "" if n == 1 else "s", target["at_least"],
        "yes" if mean >= target["at_least"] else "no")
    if best == target["over"]:
        line += "; >= %s + %.0f no (the best is %s)" % (target["over"], target["margin"], best)
    elif base:
        bar = float(np.mean(base)) + target["margin"]
        line += "; >= %s + %.0f = %.0f %s" % (target["over"], target["margin"], bar, "yes" if mean >= bar else "no")
    if judged is complete:
        higher = sorted((m for m in learners if m not in complete and np.mean(learners[m]) > mean),
                        key=lambda m: -np.mean(learners[m]))
        if higher:
            line += " (final over the methods with %d seeds; not counted, fewer seeds: %s)" % (
                target["seeds"], ", ".join("%s %.0f over %d" % (m, np.mean(learners[m]), len(learners[m]))
                                           for m in higher))
    else:
        short = [m for m in sorted(learners) if len(learners[m]) < target["seeds"]]
        line += " (not final: %s)" % "; ".join(
            (["fewer than %d seeds of %s" % (target["seeds"], ", ".join(short))] if short else []) +
            (["no %s run at %dk" % (target["over"], last_step // 1000)] if not base else []))
    print(line)
