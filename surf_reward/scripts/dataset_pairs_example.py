#!/usr/bin/python3
"""Example: load a surf-ros preference dataset (HDF5, export_dataset), build its labelled segment pairs and print
their count and the label balance. Needs numpy and h5py only (no ROS).

usage: dataset_pairs_example.py FILE.h5 [--judged]
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import surf_dataset  # noqa: E402


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if len(argv) >= 2 else 2
    try:
        dataset = surf_dataset.load(argv[1])
        pairs = surf_dataset.labelled_pairs(dataset, judged_only="--judged" in argv[2:])
    except (surf_dataset.DatasetError, OSError) as e:
        print(f"dataset_pairs_example: {e}", file=sys.stderr)
        return 1
    n, length, features = pairs["first"].shape
    start, steps = pairs["label_window"]
    balance = surf_dataset.label_balance(pairs["label"])
    skipped = int((dataset.labels["label"] == surf_dataset.SKIP_LABEL).sum())
    print(f"{argv[1]}: task {dataset.task}, commit {dataset.commit}, {len(dataset.runs)} run(s), "
          f"{len(dataset.episodes)} episodes, {len(dataset.queries['query_id'])} queries, "
          f"{len(dataset.labels['query_id'])} labels")
    print(f"{n} labelled segment pairs of {length} steps (judged on steps {start}+{steps}), "
          f"{features} features per step (obs {dataset.obs_dim} + action {dataset.action_dim})")
    print(f"label balance: first {balance['first']}, second {balance['second']}, equal {balance['equal']} "
          f"(skipped {skipped})")
    checksum = float(np.sum(pairs["first"].astype(np.float64) ** 2) + np.sum(pairs["second"].astype(np.float64) ** 2))
    print(f"feature checksum {checksum:.6e}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
