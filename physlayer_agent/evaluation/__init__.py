"""Corpus runs and scorecards (``physlayer eval``).

* :mod:`.corpus` -- the corpus YAML (version 1): photo or described scenes, plan or outcome cases;
* :mod:`.runner` -- one case = one call (plain dicts in and out), and a whole corpus;
* :mod:`.expected` -- a case's expected outcome judged on a trajectory;
* :mod:`.scorecard` -- totals, the per-case table, the diff to a previous scorecard;
* :mod:`.built_scenes` -- scenes built from package photo textures with known masks.
"""
