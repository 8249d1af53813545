# Vocabulary shared by every module: the two error channels, atomic file output.
wayfinder_module(NAME common)
