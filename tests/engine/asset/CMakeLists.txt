# (filled in by the engine/asset work)
