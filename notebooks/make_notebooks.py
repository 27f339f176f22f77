"""Write the notebooks of notebooks/ from their cell sources (run from the repo root).

The notebooks are committed unexecuted; the test suite runs them top to bottom.
"""

from __future__ import annotations

from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).parent


def nb(cells):
    book = nbf.v4.new_notebook()
    book.cells = [nbf.v4.new_markdown_cell(c[len("%%md\n"):]) if c.startswith("%%md\n")
                  else nbf.v4.new_code_cell(c) for c in cells]
    book.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                   "language": "python"}
    return book


def md(text):
    return "%%md\n" + text


WHICH_WRENCHES = [
    md("# Which wrenches does a grasp withstand?\n\nPick an object, select its MIC grasp, "
       "solve the hand's IK, build the set of withstandable wrenches once, then ask which of "
       "a task's wrenches are held and by what margin, and how the answer moves with mu, "
       "tau_max and the squeeze limit."),
    "from pathlib import Path\n\nimport matplotlib.pyplot as plt\nimport numpy as np\n\n"
    "import graspopt as go\nfrom graspopt import plot\n"
    "from graspopt.forces import Task, planar, task_wrenches\n\n"
    "ROOT = Path.cwd() if (Path.cwd() / 'problems').exists() else Path.cwd().parent",
    "obj = go.as_object(ROOT / 'problems/objects/regular_5gon.json')\n"
    "hand = go.MDH.thesis()\n"
    "mic = go.maximal_inscribed_circle(obj)\n"
    "grasp = go.select_grasp(obj, mu=0.5, mic=mic)\n"
    "ik = go.solve_ik(hand, grasp, obj=obj)[0]\n"
    "print(grasp.info['construction'], grasp.info['closure'].closed, ik.theta.round(3))",
    "fig, axs = plt.subplots(1, 2, figsize=(10, 4.5))\n"
    "d = go.distribute_forces(grasp, [0, -0.3 * 9.81, 0], hand=hand, ik=ik)\n"
    "plot.plot_grasp(obj, grasp, mic, d, ax=axs[0])\n"
    "plot.plot_hand(hand, ik, obj, grasp, ax=axs[1]);",
    md("The set is built once (vertex enumeration of the force polytope, one hull); "
       "membership of a million wrenches is one matrix product."),
    "S = go.wrench_set(grasp, hand=hand, ik=ik)\n"
    "print(len(S.vertices), 'vertices,', len(S.normals), 'facets; inscribed radius',\n"
    "      round(S.inscribed_radius, 3), 'worst direction', S.worst_direction.round(3))\n"
    "W = np.random.default_rng(0).uniform(-60, 60, (10**6, 3)) * [1, 1, 0.02]\n"
    "print('fraction of random wrenches held:', S.contains(W).mean())",
    md("A task: a 0.4 kg object in the grasp plane with gravity at 12 orientations, "
       "a 1 m/s^2 acceleration, and a box of disturbances."),
    "wrenches = []\nfor a in np.linspace(0, 2 * np.pi, 12, endpoint=False):\n"
    "    t = Task(mass=0.4, gravity=(np.cos(a), np.sin(a), 0), accel=(0.5, 0.5, 0),\n"
    "             box=((-1, -1, 0, 0, 0, -0.02), (1, 1, 0, 0, 0, 0.02)))\n"
    "    wrenches.append(planar(task_wrenches(t)))\nwrenches = np.vstack(wrenches)\n"
    "held = S.contains(wrenches)\nmargin = S.margin(wrenches)\n"
    "print(f'{held.sum()} of {len(held)} task wrenches held; smallest margin {margin.min():.2f}')",
    "fig, axs = plt.subplots(1, 2, figsize=(10, 4.5))\n"
    "plot.plot_wrench_slice(S, ('fx', 'fy'), 0.0, wrenches * [1, 1, 0], ax=axs[0])\n"
    "plot.plot_wrench_slice(S, ('fx', 'mz'), 0.0, ax=axs[1]);",
    md("Cross-check a sample against one LP per wrench:"),
    "sample = wrenches[:40]\nlp = go.withstands(grasp, sample, hand=hand, ik=ik)\n"
    "assert (lp == S.contains(sample))[np.abs(S.margin(sample)) > 1e-6].all()\nprint('agree')",
    md("How the set changes with friction, the torque limit and a squeeze limit "
       "(largest weight held straight down):"),
    "down = np.array([[0.0, -1.0, 0.0]])\nrows = []\n"
    "for mu in (0.2, 0.5, 0.8):\n"
    "    for tau in (1.0, 3.5):\n"
    "        for fmax in (None, 10.0):\n"
    "            g = grasp.with_(mu=mu)\n"
    "            s = go.wrench_set(g, hand=hand, ik=ik, tau_max=tau, f_max=fmax)\n"
    "            rows.append((mu, tau, fmax, s.max_scale(down)[0] / 9.81))\n"
    "for mu, tau, fmax, kg in rows:\n"
    "    print(f'mu {mu:.1f}  tau_max {tau:.1f} N m  f_max {fmax} N  ->  {kg:.2f} kg')",
]


def main() -> None:
    nbf.write(nb(WHICH_WRENCHES), HERE / "which_wrenches.ipynb")
    print("wrote", HERE / "which_wrenches.ipynb")


if __name__ == "__main__":
    main()
