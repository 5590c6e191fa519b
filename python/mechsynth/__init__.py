"""mechsynth for Python: planar linkages read from their files, simulated by
SUNDIALS IDAS with exact forward sensitivities, one set or a batch on C++
threads; mechsynth.torch makes a run a differentiable PyTorch layer.

    import mechsynth
    model = mechsynth.Model.load("examples/fourbar_paper.linkage")
    run = model.simulate(sensitivities=True)
    run.points      # (T, K, 2) numpy view of the C++ result
    run.jacobian    # (T, K, 2, P)
"""
from ._mechsynth import (  # noqa: F401
    BatchResult,
    FileError,
    LinkageError,
    Model,
    NumericalFailure,
    Result,
    Simulator,
    Stop,
    StopKind,
    StopReason,
    sundials_version,
)
from .dataset import Dataset, open_dataset  # noqa: F401
from .synth import Comparison, SynthesisResult, compare, synth  # noqa: F401

__all__ = [
    "BatchResult", "FileError", "LinkageError", "Model", "NumericalFailure", "Result", "Simulator", "Stop",
    "StopKind", "StopReason", "sundials_version", "Dataset", "open_dataset",
    "SynthesisResult", "synth", "Comparison", "compare",
]
