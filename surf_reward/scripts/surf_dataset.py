"""Reader of surf-ros preference datasets (HDF5 files written by `export_dataset`), with numpy and h5py only.

The layout is described field by field in docs/datasets.md. `load(path)` checks the format, the layout version,
every group and every shape, and raises DatasetError naming the file and the object otherwise.
`labelled_pairs(dataset)` builds the labelled segment pairs as train_offline trains on them.
"""
import h5py
import numpy as np

FORMAT = "surf-ros preference dataset"
LAYOUT_VERSION = 1
SKIP_LABEL = -2  # labels/label of a SKIP answer (B-Pref drops such queries: no numeric label)


class DatasetError(Exception):
    pass


def _text(value):
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


class _Checked:
    """Reads datasets and attributes of one file, failing with the file and object named."""

    def __init__(self, path, h5):
        self.path, self.h5 = path, h5

    def fail(self, what):
        raise DatasetError(f"{self.path}: {what}")

    def group(self, name):
        if name not in self.h5 or not isinstance(self.h5[name], h5py.Group):
            self.fail(f"missing group /{name.lstrip('/')}")
        return self.h5[name]

    def attr(self, node, name):
        if name not in node.attrs:
            self.fail(f"missing attribute {node.name}@{name}")
        value = node.attrs[name]
        return _text(value) if isinstance(value, (str, bytes)) else value

    def array(self, group, name, shape):
        if name not in group or not isinstance(group[name], h5py.Dataset):
            self.fail(f"missing dataset {group.name}/{name}")
        data = group[name]
        if len(data.shape) != len(shape) or any(s is not None and s != d for s, d in zip(shape, data.shape)):
            want = ", ".join("*" if s is None else str(s) for s in shape)
            self.fail(f"{data.name} has shape {list(data.shape)}, expected [{want}]")
        if h5py.check_string_dtype(data.dtype) is not None:
            return np.array([_text(v) for v in data[()]], dtype=object)
        return data[()]


class Episode:
    """One episode (Minari-like): observations [T + 1, obs_dim], actions [T, action_dim], rewards, terminations,
    truncations [T], infos (success, time_limit, model_reward) and, when exported, states (dict of arrays)."""

    def __init__(self, checked, group, obs_dim, action_dim):
        c = checked
        self.id = int(c.attr(group, "id"))
        self.run = int(c.attr(group, "run"))
        self.run_episode = int(c.attr(group, "run_episode"))
        self.first_step = int(c.attr(group, "first_step"))
        steps = int(c.attr(group, "total_steps"))
        self.observations = c.array(group, "observations", (steps + 1, obs_dim))
        self.actions = c.array(group, "actions", (steps, action_dim))
        self.rewards = c.array(group, "rewards", (steps,))
        self.terminations = c.array(group, "terminations", (steps,)).astype(bool)
        self.truncations = c.array(group, "truncations", (steps,)).astype(bool)
        infos = c.group(f"{group.name}/infos")
        self.infos = {name: c.array(infos, name, (steps,)) for name in ("success", "time_limit", "model_reward")}
        self.states = None
        if "states" in group:
            states = group["states"]
            self.states = {name: states[name][()] for name in states}
            for name, values in self.states.items():
                if values.shape[0] != steps:
                    c.fail(f"{states.name}/{name} has {values.shape[0]} rows, expected {steps}")

    def __len__(self):
        return len(self.rewards)

    def features(self, start, length):
        """obs ‖ action of steps [start, start + length), float32 [length, obs_dim + action_dim]."""
        if start < 0 or start + length > len(self):
            raise DatasetError(f"steps {start}+{length} outside episode {self.id} ({len(self)} steps)")
        return np.concatenate([self.observations[start:start + length], self.actions[start:start + length]], 1)


class Dataset:
    def __init__(self, path):
        self.path = path
        with h5py.File(path, "r") as h5:
            c = _Checked(path, h5)
            if "format" not in h5.attrs or _text(h5.attrs["format"]) != FORMAT:
                c.fail(f"not a surf-ros preference dataset (no root attribute format = '{FORMAT}')")
            version = int(c.attr(h5, "layout_version"))
            if version != LAYOUT_VERSION:
                c.fail(f"layout version {version}; this reader reads layout version {LAYOUT_VERSION}")
            self.layout_version = version
            self.task = c.attr(h5, "task")
            self.obs_dim = int(c.attr(h5, "obs_dim"))
            self.action_dim = int(c.attr(h5, "action_dim"))
            self.config = c.attr(h5, "config")  # the first run's resolved configuration (YAML text)
            self.commit = c.attr(h5, "commit")
            runs = c.group("runs")
            self.runs = []
            for r in range(int(c.attr(h5, "num_runs"))):
                if f"run_{r}" not in runs:
                    c.fail(f"missing group /runs/run_{r}")
                g = runs[f"run_{r}"]
                self.runs.append({k: c.attr(g, k) for k in ("config", "commit", "run_folder", "method", "seed")})
            episodes = c.group("episodes")
            total = int(c.attr(h5, "total_episodes"))
            if len(episodes) != total:
                c.fail(f"/episodes holds {len(episodes)} groups, total_episodes says {total}")
            self.episodes = []
            for k in range(total):
                if f"episode_{k}" not in episodes:
                    c.fail(f"missing group /episodes/episode_{k}")
                self.episodes.append(Episode(c, episodes[f"episode_{k}"], self.obs_dim, self.action_dim))
            self.queries = self._table(c, "queries", "query_id",
                                       ("run", "query_id", "round", "first_episode", "first_start",
                                        "second_episode", "second_start", "length", "label_window_start",
                                        "label_window_steps"))
            self.labels = self._table(c, "labels", "query_id",
                                      ("query_index", "run", "query_id", "round", "label", "choice",
                                       "teacher_kind", "teacher_kind_name", "teacher_id", "shown_time",
                                       "answered_time"))
            self.reward_models = self._table(c, "reward_models", "version",
                                             ("run", "version", "round", "step", "bytes", "fnv1a", "time",
                                              "format"))
            n = len(self.queries["query_id"])
            for which in ("first", "second"):
                bad = (self.queries[f"{which}_episode"] < 0) | (self.queries[f"{which}_episode"] >= total)
                if bad.any():
                    c.fail(f"/queries/{which}_episode {self.queries[f'{which}_episode'][bad][0]} is not an "
                           f"episode of the file ({total})")
            index = self.labels["query_index"]
            if ((index < 0) | (index >= n)).any() or (self.queries["query_id"][index] != self.labels["query_id"]).any():
                c.fail("/labels/query_index does not point at the rows of /queries with the labels' query ids")

    @staticmethod
    def _table(c, name, key, columns):
        group = c.group(name)
        if key not in group:
            c.fail(f"missing dataset /{name}/{key}")
        n = group[key].shape[0]
        return {column: c.array(group, column, (n,)) for column in columns}


def load(path):
    return Dataset(path)


def labelled_pairs(dataset, judged_only=False):
    """The labelled segment pairs (SKIP dropped), in the file's (run, query id) order.

    Returns a dict: first, second [n, L, obs_dim + action_dim] float32 (obs ‖ action per step), first_rewards,
    second_rewards [n, L] (true rewards), label [n] (B-Pref: 0 first preferred, 1 second, -1 equal), query_id,
    run [n], label_window (start, steps). judged_only=True cuts the segments to the judged window (L = steps).
    Every labelled query of one file must have one segment length and window unless judged_only.
    """
    q, l = dataset.queries, dataset.labels
    keep = l["label"] != SKIP_LABEL
    rows = l["query_index"][keep]
    starts, steps = q["label_window_start"][rows], q["label_window_steps"][rows]
    lengths = q["length"][rows]
    if len(rows) == 0:
        raise DatasetError(f"{dataset.path}: no labelled pairs (every label is SKIP, or there are none)")
    if judged_only:
        if len(set(steps.tolist())) != 1:
            raise DatasetError(f"{dataset.path}: labels judged on windows of different lengths")
    elif len(set(lengths.tolist())) != 1 or len(set(starts.tolist())) != 1:
        raise DatasetError(f"{dataset.path}: segments of several shapes; use judged_only=True")
    out = {name: [] for name in ("first", "second", "first_rewards", "second_rewards")}
    for row, ws, wn in zip(rows, starts, steps):
        offset, length = (ws, wn) if judged_only else (0, q["length"][row])
        for which in ("first", "second"):
            episode = dataset.episodes[q[f"{which}_episode"][row]]
            start = q[f"{which}_start"][row] + offset
            out[which].append(episode.features(start, length))
            out[f"{which}_rewards"].append(episode.rewards[start:start + length])
    result = {name: np.stack(values) for name, values in out.items()}
    result["label"] = l["label"][keep].astype(np.int64)
    result["query_id"] = l["query_id"][keep]
    result["run"] = l["run"][keep]
    result["label_window"] = (0, int(steps[0])) if judged_only else (int(starts[0]), int(steps[0]))
    return result


def label_balance(labels):
    """Counts of B-Pref labels: {'first': y == 0, 'second': y == 1, 'equal': y == -1}."""
    labels = np.asarray(labels)
    return {"first": int((labels == 0).sum()), "second": int((labels == 1).sum()),
            "equal": int((labels == -1).sum())}
