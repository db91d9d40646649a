"""Writes tests/assets/torch_reference.safetensors: a small torch.nn.Sequential MLP (`actor`) and
a 2-layer torch.nn.LSTM (`memory`) with seeded random weights, plus inputs and the outputs PyTorch
computes for them (in the gaitforge metadata's `extra`). tests/checkpoint.rs loads it into
gaitforge's layers and checks the outputs match, which pins the tensor names and layouts
(Linear [out, in] row-major, LSTM gates i, f, g, o) to PyTorch's.

Run: python make_torch_reference.py  (needs torch and safetensors; the result is committed).
"""
import json
import torch
from safetensors.torch import save_file

torch.manual_seed(7)
actor = torch.nn.Sequential(torch.nn.Linear(5, 4), torch.nn.ELU(), torch.nn.Linear(4, 3))
memory = torch.nn.LSTM(3, 4, num_layers=2)
x = torch.randn(6, 5)                 # [batch, features]
seq = torch.randn(5, 2, 3)            # [steps, batch, features]
h0 = torch.randn(2, 2, 4)             # [layers, batch, hidden]
c0 = torch.randn(2, 2, 4)
with torch.no_grad():
    y = actor(x)
    out, (hn, cn) = memory(seq, (h0, c0))
tensors = {f"actor.{k}": v.contiguous() for k, v in actor.state_dict().items()}
tensors.update({f"memory.{k}": v.contiguous() for k, v in memory.state_dict().items()})
shapes = {k: list(v.shape) for k, v in tensors.items()}
meta = {
    "gaitforge_version": "torch-fixture",
    "kind": "torch_reference",
    "observation_layout": None,
    "normalizers": {},
    "config": None,
    "shapes": shapes,
    "extra": {
        "x": x.flatten().tolist(),
        "actor_out": y.flatten().tolist(),
        "seq": seq.flatten().tolist(),
        "h0": h0.flatten().tolist(),
        "c0": c0.flatten().tolist(),
        "lstm_out": out.flatten().tolist(),
        "hn": hn.flatten().tolist(),
        "cn": cn.flatten().tolist(),
        "torch": torch.__version__,
    },
}
save_file(tensors, "torch_reference.safetensors", metadata={"gaitforge": json.dumps(meta), "format": "pt"})
