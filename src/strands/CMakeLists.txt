# strands: the procedural strand model, its offline renderer (the source of the synthetic units
# and BTFs) and TressFX (.tfx) reading; below material and btf, which both use it.
pelt_module(strands pelt_io)
