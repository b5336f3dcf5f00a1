"""A small ONNX graph builder shared by the model conversions (convert_efficientnet.py,
convert_minilm.py): unique node names, float constants as initialisers, nodes appended in order.
Each conversion subclasses it with its own layers."""

import numpy as np
from onnx import helper, numpy_helper


class Graph:
    def __init__(self, sd):
        self.sd, self.nodes, self.inits, self.n = sd, [], [], 0

    def name(self, p):
        self.n += 1
        return f"{p}_{self.n}"

    def const(self, arr, p, dtype=np.float32):
        n = self.name(p)
        self.inits.append(numpy_helper.from_array(np.ascontiguousarray(np.asarray(arr).astype(dtype)), n))
        return n

    def op(self, kind, inputs, p=None, **attrs):
        y = self.name(p or kind.lower())
        self.nodes.append(helper.make_node(kind, inputs, [y], **attrs))
        return y
