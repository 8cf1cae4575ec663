"""The folded actor (:mod:`genrob.deploy.fold`) as an ONNX graph: ``obs (N, obs_dim) -> action (N, act_dim)``.

Written node by node with ``onnx.helper`` rather than traced from torch: the graph is a dozen standard operators
(Gemm, Relu, Tanh, Slice, Concat, Less, Cast), float32 throughout, and contains nothing but what
``FoldedActor.__call__`` computes, so anything that runs ONNX opset 17 runs it.
"""

from __future__ import annotations

import numpy as np

from genrob.deploy.fold import FoldedActor

OPSET = 17
INPUT, OUTPUT = "obs", "action"


def build_model(folded: FoldedActor, doc: str = ""):
    """An ``onnx.ModelProto`` computing ``folded``'s deterministic action (checked by ``onnx.checker``)."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    inits, nodes = [], []

    def const(name: str, value) -> str:
        inits.append(numpy_helper.from_array(np.asarray(value, dtype=np.float32 if np.asarray(value).dtype.kind == "f"
                                                        else np.int64), name))
        return name

    def node(op: str, inputs: list[str], out: str, **attrs) -> str:
        nodes.append(helper.make_node(op, inputs, [out], name=out, **attrs))
        return out

    def slice_cols(src: str, start: int, stop: int | None, out: str) -> str:
        stop = np.iinfo(np.int64).max if stop is None else stop
        return node("Slice", [src, const(f"{out}.starts", [start]), const(f"{out}.ends", [stop]),
                              const(f"{out}.axes", [1])], out)

    h = INPUT
    extra = None
    if folded.obs_dim > folded.base_obs_dim:
        h = slice_cols(INPUT, 0, folded.base_obs_dim, "base_obs")
        extra = slice_cols(INPUT, folded.base_obs_dim, None, "extra_obs")
    last = len(folded.layers) - 1
    for i, layer in enumerate(folded.layers):
        p = f"l{i}"
        y = node("Gemm", [h, const(f"{p}.W", layer.weight), const(f"{p}.b", layer.bias)], f"{p}.y", transB=1)
        r = layer.residual
        if r is not None:
            inp = node("Concat", [y, extra], f"{p}.res_in", axis=1) if r.gate is not None else y
            d = node("Gemm", [inp, const(f"{p}.down.W", r.down_w), const(f"{p}.down.b", r.down_b)], f"{p}.down",
                     transB=1)
            d = node("Relu", [d], f"{p}.down_relu")
            u = node("Gemm", [d, const(f"{p}.up.W", r.up_w), const(f"{p}.up.b", r.up_b)], f"{p}.up", transB=1)
            res = node("Mul", [u, const(f"{p}.scale", [r.scale])], f"{p}.res")
            if r.gate is not None:
                col, thr = r.gate
                ncol = folded.obs_dim - folded.base_obs_dim
                col = col % ncol
                dcol = slice_cols(extra, col, col + 1, f"{p}.d")
                g = node("Less", [dcol, const(f"{p}.d_ths", [thr])], f"{p}.gate_bool")
                g = node("Cast", [g], f"{p}.gate", to=TensorProto.FLOAT)
                res = node("Mul", [res, g], f"{p}.res_gated")
            y = node("Add", [y, res], f"{p}.out")
        h = node("Relu", [y], f"{p}.relu") if i < last else y
    mean = slice_cols(h, 0, folded.act_dim, "mean")
    t = node("Tanh", [mean], "squashed")
    t = node("Mul", [t, const("action_scale", folded.action_scale)], "scaled")
    node("Add", [t, const("action_bias", folded.action_bias)], OUTPUT)
    graph = helper.make_graph(
        nodes, "genrob_policy",
        [helper.make_tensor_value_info(INPUT, TensorProto.FLOAT, ["batch", folded.obs_dim])],
        [helper.make_tensor_value_info(OUTPUT, TensorProto.FLOAT, ["batch", folded.act_dim])],
        initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="genrob",
                              doc_string=doc)
    model.ir_version = min(model.ir_version, 10)  # readable by onnxruntime releases of the last two years
    onnx.checker.check_model(model, full_check=True)
    return model
