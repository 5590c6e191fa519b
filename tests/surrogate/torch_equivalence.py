"""Forward pass of the PyTorch peer network with mechsynth's weights.

usage: torch_equivalence.py PEER_DIR MODEL.msnet INPUT.f32 OUTPUT.f32

Reads a mechsynth model file (magic, u32 header length, header, then per
weight array u32 rows, u32 cols and float32 data in row-major order), maps
the arrays onto the peer's PaperNet (torch gate order r, z, n against
Keras' z, r, h), runs one 500 x 2 input and writes the 6 outputs.
"""
import struct
import sys

import numpy as np
import torch

sys.path.insert(0, sys.argv[1])
from torch_paper_net import PaperNet  # noqa: E402  (the peer, read at test time)

blob = open(sys.argv[2], "rb").read()
assert blob[:5] == b"MSNET", "not a mechsynth network file"
(hl,) = struct.unpack_from("<I", blob, 8)
pos = 12 + hl
arrays = []
while pos < len(blob) - 8:
    r, c = struct.unpack_from("<II", blob, pos)
    pos += 8
    a = np.frombuffer(blob, dtype="<f4", count=r * c, offset=pos).reshape(r, c)
    pos += 4 * r * c
    arrays.append(a.astype(np.float32))
D, P, pb, W1, U1, b1, W2, U2, b2, Wd, bd = arrays


def gru_to_torch(W, U, b):
    u = U.shape[0]
    z, r, h = slice(0, u), slice(u, 2 * u), slice(2 * u, 3 * u)
    order = lambda M: np.concatenate([M[:, r], M[:, z], M[:, h]], axis=1)  # torch: r, z, n
    return order(W).T.copy(), order(U).T.copy(), order(b[0:1])[0].copy(), order(b[1:2])[0].copy()


net = PaperNet()
with torch.no_grad():
    net.depthwise.weight.copy_(torch.from_numpy(D.T.copy()).unsqueeze(1))     # (C, 1, K)
    net.pointwise.weight.copy_(torch.from_numpy(P.T.copy()).unsqueeze(2))     # (F, C, 1)
    net.pointwise.bias.copy_(torch.from_numpy(pb[0].copy()))
    for g, (W, U, b) in ((net.gru1, (W1, U1, b1)), (net.gru2, (W2, U2, b2))):
        wih, whh, bih, bhh = gru_to_torch(W, U, b)
        g.weight_ih_l0.copy_(torch.from_numpy(wih))
        g.weight_hh_l0.copy_(torch.from_numpy(whh))
        g.bias_ih_l0.copy_(torch.from_numpy(bih))
        g.bias_hh_l0.copy_(torch.from_numpy(bhh))
    net.dense.weight.copy_(torch.from_numpy(Wd.T.copy()))
    net.dense.bias.copy_(torch.from_numpy(bd[0].copy()))
    x = np.fromfile(sys.argv[3], dtype="<f4").reshape(1, 500, 2)
    y = net(torch.from_numpy(x)).numpy().astype("<f4")
y.tofile(sys.argv[4])
