"""The analysis layer, free of pydrake: traces of a run (``traces``) and their figures
(``plots``). Redrawing a run's figures needs numpy and matplotlib only."""
