"""Run a policy exported by `gaitforge export` with onnxruntime (docs/deploy.md).

    python3 docs/deploy_example.py policy.onnx [--expect actions.json]

Prints what the file's metadata says, then runs three control steps on a robot standing
level under a zero command, carrying the previous action and (for a student) the LSTM state
from step to step as a controller would. With --expect, the first step's actions are
compared with a JSON list of values.
"""

import argparse
import json
import sys

import numpy as np
import onnxruntime as ort


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("--expect", help="JSON list: the actions the first step must give")
    args = ap.parse_args()

    runtime = ort.InferenceSession(args.model, providers=["CPUExecutionProvider"])
    props = runtime.get_modelmeta().custom_metadata_map
    meta = {k[len("gaitforge."):]: v for k, v in props.items() if k.startswith("gaitforge.")}
    slots = json.loads(meta["observation_slots"])
    joints = json.loads(meta["joints"])
    print(f"{meta['kind']} policy for {meta['robot']}: {len(slots)} observation values, "
          f"{len(joints)} joints, one step every {meta['policy_dt']} s, "
          f"kp {meta['kp']}, kd {meta['kd']}")

    # The observation a level robot at rest reads under a zero command: unit gravity
    # (0, 0, -1) in the base frame, every other value 0 (docs/observations.md).
    obs = np.zeros((1, len(slots)), dtype=np.float32)
    obs[0, slots.index("projected_gravity_z")] = -1.0
    last_action = [i for i, s in enumerate(slots) if s.startswith("last_action[")]

    feeds = {"obs": obs}
    recurrent = "h_in" in [i.name for i in runtime.get_inputs()]
    if recurrent:
        shape = (int(meta["lstm_layers"]), 1, int(meta["lstm_hidden"]))
        feeds["h_in"] = np.zeros(shape, dtype=np.float32)  # zeros at an episode's start
        feeds["c_in"] = np.zeros(shape, dtype=np.float32)

    names = [o.name for o in runtime.get_outputs()]
    first = None
    for step in range(3):
        out = dict(zip(names, runtime.run(None, feeds)))
        actions, targets = out["actions"][0], out["joint_targets"][0]
        if first is None:
            first = actions.copy()
        print(f"step {step}: joint targets (rad) " +
              " ".join(f"{q:+.3f}" for q in targets[:6]) + " ...")
        # What the next observation carries over: the action just taken and the memory.
        obs[0, last_action] = np.clip(actions, -float(meta["clip_actions"]),
                                      float(meta["clip_actions"]))
        if recurrent:
            feeds["h_in"], feeds["c_in"] = out["h_out"], out["c_out"]

    if args.expect:
        with open(args.expect) as f:
            expected = np.asarray(json.load(f), dtype=np.float32)
        diff = float(np.max(np.abs(first - expected)))
        if diff > 1e-5:
            print(f"the first step's actions differ from {args.expect} by {diff:.2e}")
            sys.exit(1)
        print(f"the first step's actions match {args.expect} (max diff {diff:.2e})")


if __name__ == "__main__":
    main()
