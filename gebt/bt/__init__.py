"""Behaviour trees on the host: the canonical tree model and its exports, the compiler to
bytecode (the format of :mod:`gebt.kernels.bytecode`) and the program store."""
