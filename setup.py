"""Build hook: ship the repository's ``problems/`` libraries inside the package.

``problems/`` stays the one copy in the repository (and paths such as
``problems/objects/L_shape.json`` keep working from its root); a wheel gets a
copy at ``graspopt/_problems/`` so that ``graspopt bench builtin``, ``bench ycb``
and ``graspopt grasp <object name>`` work from any folder after ``pip install .``.
:mod:`graspopt.data` finds whichever is there.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

#: the data of problems/ that is shipped (the generator scripts stay in the repository)
LIBRARIES = ("objects", "tasks", "ycb", "procedural")


class build_py_with_problems(build_py):  # noqa: N801  (setuptools' naming)
    def run(self):
        super().run()
        src = Path(__file__).resolve().parent / "problems"
        dst = Path(self.build_lib) / "graspopt" / "_problems"
        for lib in LIBRARIES:
            for f in sorted((src / lib).glob("*.json")):
                (dst / lib).mkdir(parents=True, exist_ok=True)
                shutil.copyfile(f, dst / lib / f.name)


setup(cmdclass={"build_py": build_py_with_problems})
