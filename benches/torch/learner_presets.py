"""PyTorch-CPU counterparts of `gaitforge bench learner --preset stage2|amp|student` (the stage1
preset's counterpart is shared/anchors/torch_ppo_update.py). Same sizes, same math, synthetic
data; for side-by-side timing only, nothing in gaitforge depends on it.

Usage: python learner_presets.py PRESET THREADS   -> one JSON line
"""
import json, sys, time
import torch
import torch.nn as nn

preset, threads = sys.argv[1], int(sys.argv[2])
torch.set_num_threads(threads)
torch.manual_seed(0)
ENVS, STEPS, EPOCHS, MBS = 4096, 24, 5, 4
N = ENVS * STEPS


def mlp(i, hs, o, out_act=None):
    layers = []
    for h in hs:
        layers += [nn.Linear(i, h), nn.ELU()]
        i = h
    layers.append(nn.Linear(i, o))
    if out_act is not None:
        layers.append(out_act)
    return nn.Sequential(*layers)


def stage2():
    obs_dim, act = 292, 18
    ge, gp = mlp(187, [256, 128], 16), mlp(42, [64, 32], 8)
    low = mlp(16 + 8 + 63, [256, 128, 64], act, nn.Tanh())
    critic = mlp(obs_dim, [512, 256, 128], 1)
    std = nn.Parameter(torch.ones(act))
    params = list(ge.parameters()) + list(gp.parameters()) + list(low.parameters()) + list(critic.parameters()) + [std]
    opt = torch.optim.Adam(params, lr=1e-3)

    def actor(o):
        return low(torch.cat([ge(o[:, 105:292]), gp(o[:, 63:105]), o[:, 0:63]], dim=1))

    obs = torch.randn(N, obs_dim)
    a = torch.randn(N, act)
    with torch.no_grad():
        logp_old = torch.distributions.Normal(actor(obs), std).log_prob(a).sum(-1)
        v_old = critic(obs).squeeze(-1)
    adv = torch.randn(N)
    ret = v_old + torch.randn(N)

    def update(epochs):
        for _ in range(epochs):
            for idx in torch.randperm(N).chunk(MBS):
                dist = torch.distributions.Normal(actor(obs[idx]), std)
                ratio = torch.exp(dist.log_prob(a[idx]).sum(-1) - logp_old[idx])
                surr = torch.max(-adv[idx] * ratio, -adv[idx] * ratio.clamp(0.8, 1.2)).mean()
                v = critic(obs[idx]).squeeze(-1)
                vc = v_old[idx] + (v - v_old[idx]).clamp(-0.2, 0.2)
                vl = torch.max((v - ret[idx]) ** 2, (vc - ret[idx]) ** 2).mean()
                loss = surr + vl - 0.01 * dist.entropy().sum(-1).mean()
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, 1.0)
                opt.step()

    update(1)
    t = time.perf_counter()
    update(EPOCHS)
    return time.perf_counter() - t


def amp():
    d = 42
    trunk = nn.Sequential(nn.Linear(2 * d, 1024), nn.ELU(), nn.Linear(1024, 512), nn.ELU())
    head = nn.Linear(512, 1)
    opt = torch.optim.Adam([{"params": trunk.parameters(), "weight_decay": 1e-3},
                            {"params": head.parameters(), "weight_decay": 1e-1}], lr=1e-3)
    policy = torch.randn(N, 2 * d)
    expert = torch.randn(N, 2 * d) * 0.5 + 0.3
    B = N // MBS

    def step():
        pi = policy[torch.randint(N, (B,))]
        ex = expert[torch.randint(N, (B,))].clone().requires_grad_(True)
        d_pi = head(trunk(pi))
        d_ex = head(trunk(ex))
        lsgan = ((d_ex - 1) ** 2).mean() + ((d_pi + 1) ** 2).mean()
        g = torch.autograd.grad(d_ex, ex, torch.ones_like(d_ex), create_graph=True)[0]
        gp = 5.0 * (g.norm(2, dim=1) ** 2).mean()
        opt.zero_grad()
        (lsgan + gp).backward()
        opt.step()

    step()
    t = time.perf_counter()
    for _ in range(EPOCHS * MBS):
        step()
    return time.perf_counter() - t


def student():
    od, act, lat = 63, 18, 24
    memory = nn.LSTM(60, 256, num_layers=3)
    gm = mlp(256, [256, 128], lat)
    low = mlp(lat + od, [256, 128, 64], act, nn.Tanh())
    params = list(memory.parameters()) + list(gm.parameters()) + list(low.parameters())
    opt = torch.optim.Adam(params, lr=1e-3)
    obs = torch.randn(STEPS, ENVS, od)
    a_t = torch.randn(STEPS, ENVS, act)
    l_t = torch.randn(STEPS, ENVS, lat)
    h0 = 0.1 * torch.randn(3, ENVS, 256)
    c0 = 0.1 * torch.randn(3, ENVS, 256)

    def update(epochs):
        for _ in range(epochs):
            for idx in torch.randperm(ENVS).chunk(MBS):
                o = obs[:, idx]
                m, _ = memory(o[..., :60], (h0[:, idx], c0[:, idx]))
                l = gm(m)
                a = low(torch.cat([l, o], dim=-1))
                loss = ((a - a_t[:, idx]) ** 2).mean() + ((l - l_t[:, idx]) ** 2).mean()
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, 1.0)
                opt.step()

    update(1)
    t = time.perf_counter()
    update(EPOCHS)
    return time.perf_counter() - t


dt = {"stage2": stage2, "amp": amp, "student": student}[preset]()
samples = N * EPOCHS * (2 if preset == "amp" else 1)
print(json.dumps({"impl": "torch-cpu", "torch": torch.__version__, "preset": preset, "threads": threads,
                  "samples": N, "seconds_per_update": dt, "samples_per_s": samples / dt}))
