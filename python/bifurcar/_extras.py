"""Optional conveniences of `Branch`: a pandas DataFrame and a matplotlib figure. Neither
library is a dependency of bifurcar; each is imported when its method is called."""

from __future__ import annotations


def to_pandas(branch):
    """One row per point: every quantity of `branch.names`, `stable` and `unstable`."""
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("Branch.to_pandas() needs pandas: pip install pandas") from e
    columns = {name: branch[name] for name in branch.names}
    columns["stable"] = branch.stable
    columns["unstable"] = branch.unstable
    return pandas.DataFrame(columns)


def _runs(stable):
    """(start, end, stable) index ranges of equal stability; neighbouring runs share
    their boundary point so that the drawn curve has no gap."""
    runs = []
    start = 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            runs.append((start, min(i + 1, len(stable)), bool(stable[start])))
            start = i
    return runs


def plot(branch, x=None, y=None, ax=None, **style):
    """Draws `y` against `x` of `branch`: stable parts solid, unstable dashed, special
    points marked and labelled. Returns the axes."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("Branch.plot() needs matplotlib: pip install matplotlib") from e
    x = x or branch.continuation_parameter
    if y is None:
        y = (branch.derived or branch.variables)[0]
    ax = ax if ax is not None else plt.gca()
    xs, ys, stable = branch[x], branch[y], branch.stable
    color = style.pop("color", None)
    label = style.pop("label", branch.problem)
    for start, end, is_stable in _runs(stable):
        (line,) = ax.plot(
            xs[start:end],
            ys[start:end],
            linestyle="-" if is_stable else "--",
            color=color,
            label=label,
            **style,
        )
        color = line.get_color()
        label = None
    for sp in branch.special_points:
        try:
            px, py = sp[x], sp[y]
        except KeyError:
            continue
        ax.plot([px], [py], marker="o", color=color, markersize=4, linestyle="none")
        ax.annotate(sp.label, (px, py), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    return ax
