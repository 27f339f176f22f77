"""Physics in the loop: graspopt's grasps executed in MuJoCo (optional extra ``sim``).

Importing this package imports MuJoCo; ``graspopt`` itself never does
(``graspopt.simulate`` is loaded on first use).
"""
