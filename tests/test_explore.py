"""Explore gains: a map over two settings in background workers, cancel, load a cell."""

from __future__ import annotations

import numpy as np
from test_classroom import notices
from tools.waits import wait_for
from tools.wire import WireClient

import gyrodemo as gd
from gyrodemo.app.jobs.background import BackgroundPool
from gyrodemo.app.jobs.explore import Exploration, axis


def test_a_map_fills_in_loads_a_cell_and_cancels(live_app):
    app = live_app()
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: c.uuid_of("Map it") is not None, 30)
        assert wait_for(lambda: len(app.classroom.panels) == 1)  # its callbacks are wired
        c.set_gui(c.uuid_of("x steps"), 3)
        c.set_gui(c.uuid_of("y steps"), 2)
        c.set_gui(c.uuid_of("Map it"), True)
        explorer = app.classroom.shared.explorer
        assert wait_for(lambda: explorer.current is not None and explorer.current.finished, 120)
        job = explorer.current
        assert job.done == 6 and (job.x_field, job.y_field) == ("k_pg", "rho")
        # the map shows near the top of the panel, above Gains, once it runs
        folders = {
            m["props"]["label"]: m["props"]["order"]
            for m in c.messages()
            if m["type"] == "GuiFolderMessage"
        }
        others = [v for k, v in folders.items() if k not in ("Gain map", "Open question")]
        assert folders["Gain map"] < min(others)
        panel = app.classroom.panels[next(iter(app.classroom.panels))]
        assert wait_for(lambda: panel.explore.folder.visible)
        assert job.xs == (0.0, 100.0, 200.0) and job.ys == (10.0, 200.0)
        # physics: more k_p^g keeps the hand nearer the line, at either rho
        assert job.values[0, 0] > job.values[0, 2] and job.values[1, 0] > job.values[1, 2]
        assert wait_for(lambda: any("6 of 6 runs · done" in str(m) for m in c.messages()), 10)
        bar = app.classroom.panels[next(iter(app.classroom.panels))].explore.bar
        assert wait_for(lambda: bar.value == 100.0 and not bar.animated)
        assert wait_for(lambda: panel.explore.cancel.disabled)  # nothing left to cancel
        # pick a cell and load its gains into the live run
        cells = (c.uuid_of("Cell x"), c.uuid_of("Cell y"))  # relabelled "Cell k_pg", "Cell rho"
        assert wait_for(lambda: "Cell k_pg" in str(c.messages()), 10)
        c.set_gui(cells[0], "200")
        c.set_gui(cells[1], "10")
        c.set_gui(c.uuid_of("Load these gains"), True)
        sc = lambda: app.session.scenario  # noqa: E731
        assert wait_for(lambda: sc().k_pg == 200.0 and sc().value("rho") == 10.0)
        # a big map, cancelled: the cells not started are dropped, the class runs on
        c.set_gui(c.uuid_of("x steps"), 20)
        c.set_gui(c.uuid_of("y steps"), 20)
        c.set_gui(c.uuid_of("Map it"), True)
        assert wait_for(lambda: explorer.current is not job, 10)
        big = explorer.current
        c.set_gui(c.uuid_of("Cancel map"), True)
        assert wait_for(lambda: big.cancelled and big.finished, 60)
        assert big.done < big.total
        assert wait_for(lambda: any("runs dropped" in n for n in notices(c)))
        t = app.session.latest().t
        assert wait_for(lambda: app.session.latest().t > t + 0.3)
        # a bad axis is refused with the reason, nothing starts
        c.set_gui(c.uuid_of("y setting"), "k_pg")
        c.set_gui(c.uuid_of("Map it"), True)
        assert wait_for(lambda: any("the two settings must differ" in n for n in notices(c)))
        assert explorer.current is big
    finally:
        c.close()
        app.stop()


def test_an_exploration_reports_a_diverging_cell_as_a_cross():
    pool = BackgroundPool(workers=1)
    try:
        base = gd.scenario("line-2dof")
        job = Exploration(
            pool, base, ("K_p", (10.0, 1000.0)), ("dt_s", (0.01,)), "max_path_deviation_m"
        )
        assert wait_for(lambda: job.finished, 60)
        assert job.diverged.tolist() == [[False, True]]
        assert np.isfinite(job.values[0, 0]) and np.isnan(job.values[0, 1])
        assert job.csv().decode().splitlines()[2].endswith(",true")
        assert job.png()[:4] == b"\x89PNG"
    finally:
        pool.close()


def test_the_axis_values_are_even_and_rounded():
    assert axis(0.0, 200.0, 5) == (0.0, 50.0, 100.0, 150.0, 200.0)
    assert axis(1.0, 2.0, 1) == (1.0,)
