"""arcloc from a notebook: run a scenario, look at its tables, plot it, save it; several
scenarios and seeds at once. Run as a script (``python examples/notebook_api.py``) or paste the
cells into Jupyter: nothing here switches the matplotlib backend.
"""

# %% one scenario, the paper's profile with a gyro bias, one extra localizer
import sim

r = sim.run("four_way/left_turn", profile="paper", seed=0, localizers=["heading_profile"],
            overrides={"can.yaw_rate.bias_dps": 0.2})
print(r)

# %% its tables: the summary (one row), the long form (one row per estimator), the trace
print(r.metrics_long[["estimator", "rmse_x", "rmse_y", "rmse_along", "rmse_cross"]])
trace = r.trace
print(trace[["t", "truth_lat", "truth_lon", "mm_lat", "mm_lon"]].dropna().head())

# %% the figure: a matplotlib Figure (shown inline in a notebook); or the map into your axes
fig = r.plot()
print(type(fig).__name__, len(fig.axes), "panels")

# %% several scenarios x seeds, then one table to group
many = sim.run_many(["four_way/left_turn", "roundabout/through"], seeds=[0, 1])
table = many.metrics_long
print(table.groupby(["scenario", "estimator"])["rmse_x"].mean().unstack())

# %% a bad name is a ConfigError with one clear line
try:
    sim.run("four_way/left_trun")
except sim.ConfigError as error:
    print(error)
