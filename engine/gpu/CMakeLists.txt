# (filled in by the engine/gpu work)
