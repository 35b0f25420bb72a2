"""Model-independent numerics: each module is tested on textbook problems and imports nothing from the analyses."""
