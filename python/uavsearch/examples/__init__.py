"""Small worked examples of the extension points: a Python planner
(``planners.Frontier``) and an ask/tell optimizer for the optimizer bridge
(``optimizers.CrossEntropy``). Used by the user guide and the tests."""
