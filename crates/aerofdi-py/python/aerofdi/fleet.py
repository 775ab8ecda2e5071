"""Fleet-scale runs on a Dask cluster (``pip install ./crates/aerofdi-py[dask]``).

Each flight is one task: a worker reads it (a path it can see, or a DataFrame sent to it), runs
the campaign or the monitor on it, and sends back only the results. :func:`evaluate` adds the
per-flight counts, so its result equals :func:`aerofdi.evaluate` on the same flights (counts
exactly, sums of delays and errors up to their order of addition); :func:`monitor` returns
every flight's events with a ``flight`` column.

The per-flight functions :func:`evaluate_flight` and :func:`monitor_flight` need no Dask: any
scheduler that maps a function over flights (Spark's ``mapInPandas``, a process pool) can call
them and hand the states to :func:`merge`.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence

import pandas as pd

from . import Evaluation, FlightLike, Model, _flight_arg, _native, _settings

__all__ = ["evaluate", "evaluate_flight", "merge", "monitor", "monitor_flight", "settings"]


def _flight_name(flight: FlightLike, index: int) -> str:
    if isinstance(flight, pd.DataFrame):
        return str(flight.attrs.get("name", f"<DataFrame {index}>"))
    return os.fspath(flight)


def settings(
    sensors: Optional[Sequence[str]] = None,
    amplitudes: int = 50,
    onsets: int = 10,
    window_s: float = 10.0,
    max_fault: Optional[Mapping[str, float]] = None,
    online: bool = True,
    trace_method: str = "rbe-pr",
) -> Dict[str, Any]:
    """The campaign settings :func:`evaluate_flight` takes, from the options of
    :func:`aerofdi.evaluate` (without timing: it is per process)."""
    return _settings(sensors, amplitudes, onsets, window_s, max_fault, online, trace_method,
                     False)


def evaluate_flight(model: Model, flight: FlightLike, settings: Mapping[str, Any]) -> str:
    """The campaigns on one flight, as the state :func:`merge` takes (JSON text)."""
    native = _native.evaluate(model._native, [_flight_arg(flight, 0, model._columns())], **settings)
    return str(native.state())


def merge(model: Model, states: Sequence[str]) -> Evaluation:
    """The evaluation of all the flights of ``states`` (from :func:`evaluate_flight`, in
    order)."""
    return Evaluation(_native.merge_evaluations(model._native, list(states)))


def evaluate(model: Model, flights: Iterable[FlightLike], client: Any, **options: Any) -> Evaluation:
    """:func:`aerofdi.evaluate` spread over the workers of ``client`` (a
    ``dask.distributed.Client``), one task per flight; ``options`` are those of
    :func:`aerofdi.evaluate` (:func:`settings`). Every flight needs a full observation window
    for an onset when ``online`` is set. Table 1's timing is not measured."""
    shared = client.scatter(model, broadcast=True)
    campaign = settings(**options)
    futures = [
        client.submit(evaluate_flight, shared, flight, campaign, pure=False)
        for flight in flights
    ]
    if not futures:
        raise _native.EvaluateError("evaluate: no evaluation flight given")
    return merge(model, client.gather(futures))


def monitor_flight(
    model: Model, flight: FlightLike, method: str = "rbe-tr", name: Optional[str] = None
) -> pd.DataFrame:
    """The monitor's events on one flight (``model.monitor(method).run(flight)``) with a
    ``flight`` column first."""
    events = model.monitor(method).run(flight)
    events.insert(0, "flight", name if name is not None else _flight_name(flight, 0))
    return events


def monitor(
    model: Model, flights: Iterable[FlightLike], client: Any, method: str = "rbe-tr"
) -> pd.DataFrame:
    """The monitor on every flight, one task per flight on the workers of ``client``: all
    events, in flight order, with a ``flight`` column (the path, or ``df.attrs["name"]``)."""
    shared = client.scatter(model, broadcast=True)
    futures = [
        client.submit(monitor_flight, shared, flight, method, _flight_name(flight, k), pure=False)
        for k, flight in enumerate(flights)
    ]
    frames: List[pd.DataFrame] = client.gather(futures)
    if not frames:
        return pd.DataFrame(columns=["flight", "time", "kind", "sensor", "amplitude"])
    return pd.concat(frames, ignore_index=True)
