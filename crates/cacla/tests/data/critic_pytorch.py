"""Reference values for crates/cacla/tests/critic_pytorch.rs: a CACLA+Var critic updated the
way PyTorch computes it, for both critic gradients.

    python3 critic_pytorch.py > critic_pytorch.json      (needs torch; written with 2.x on CPU)

The critic is a 4-6-5-1 softplus MLP (nn.Linear init from torch.manual_seed(7)); each step
takes one transition (s, r, s', terminal), computes V(s) and V(s') with the pre-update critic,
the target y = r + (1 - terminal) * gamma * V(s'), and one Adam step on MSELoss(V(s), y):
"semi" detaches V(s'), "residual" does not (as a TD target built from an undetached critic
output). Parameters are written as the Rust Mlp stores them: per layer the weight matrix
column-major (PyTorch's weight transposed, flattened) and then the bias.
"""
import json

import torch

GAMMA, LR = 0.9, 1e-2


def flat(net):
    out = []
    for layer in net:
        if isinstance(layer, torch.nn.Linear):
            out += layer.weight.detach().t().reshape(-1).tolist()
            out += layer.bias.detach().tolist()
    return out


def transitions():
    g = torch.Generator().manual_seed(11)
    for k in range(8):
        s = (torch.rand(4, generator=g) * 2 - 1).tolist()
        s2 = (torch.rand(4, generator=g) * 2 - 1).tolist()
        yield {"state": s, "next_state": s2, "reward": float(k % 3 == 0), "terminal": k == 5}


def run(residual, steps, init):
    torch.manual_seed(7)
    net = torch.nn.Sequential(
        torch.nn.Linear(4, 6), torch.nn.Softplus(), torch.nn.Linear(6, 5), torch.nn.Softplus(),
        torch.nn.Linear(5, 1),
    )
    if init is not None:
        assert flat(net) == init
    opt = torch.optim.Adam(net.parameters(), lr=LR)
    loss_fn = torch.nn.MSELoss()
    after, deltas = [], []
    for t in steps:
        s = torch.tensor(t["state"], dtype=torch.float32)
        s2 = torch.tensor(t["next_state"], dtype=torch.float32)
        r = torch.tensor(t["reward"], dtype=torch.float32)
        term = torch.tensor(t["terminal"], dtype=torch.int64).unsqueeze(0)
        v = net(s)
        v2 = net(s2)
        if not residual:
            v2 = v2.detach()
        y = r + (1 - term) * GAMMA * v2
        deltas.append(y.item() - v.item())
        opt.zero_grad()
        loss_fn(net(s), y).backward()
        opt.step()
        after.append(flat(net))
    return after, deltas


steps = list(transitions())
torch.manual_seed(7)
init_net = torch.nn.Sequential(
    torch.nn.Linear(4, 6), torch.nn.Softplus(), torch.nn.Linear(6, 5), torch.nn.Softplus(),
    torch.nn.Linear(5, 1),
)
init = flat(init_net)
out = {"torch": torch.__version__, "gamma": GAMMA, "learning_rate": LR, "hidden": [6, 5],
       "initial_params": init, "steps": steps}
for name in ["semi", "residual"]:
    after, deltas = run(name == "residual", steps, init)
    out[name] = {"params_after_each_step": after, "td_errors": deltas}
print(json.dumps(out, indent=1))
