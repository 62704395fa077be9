"""The Python surface follows the library's registries, and round-trips."""

from __future__ import annotations

import inspect
import pickle

import pytest
import qcar
from qcar import _qcar, roads


def keywords(f):
    return [p.name for p in inspect.signature(f).parameters.values() if p.kind == p.KEYWORD_ONLY]


def test_vehicle_keywords_are_the_librarys_parameters():
    names = [p[0] for p in qcar.PARAMETERS]
    elements = [k["name"] for k in _qcar.element_kinds()]
    assert keywords(qcar.Vehicle.__init__)[4:] == names + elements
    assert names[:3] == ["ms", "mus", "k1"]
    assert elements == ["spring", "damper", "bump_stop", "rebound_stop", "friction"]


@pytest.mark.parametrize(
    "kind", [k for k in _qcar.road_kinds() if k["name"] != "profile"], ids=lambda k: k["name"]
)
def test_each_road_class_takes_its_kinds_fields(kind):
    cls = {c.kind: c for c in roads.Road.__subclasses__()}[kind["name"]]
    fields = [f["name"] for f in kind["fields"]]
    got = ["class" if k == "road_class" else k for k in keywords(cls.__init__)]
    assert sorted(got) == sorted(fields)
    # The class with no keyword is the kind's defaults, as the program's one-line form.
    assert cls().describe() == qcar.road(kind["name"]).describe()


def test_presets_and_vehicles():
    names = [p["name"] for p in qcar.presets()]
    assert names == ["car", "bus", "car-nl", "bus-nl"]
    car = qcar.Vehicle.preset("car-nl", k1=25000.0)
    assert car.parameters["k1"] == 25000.0 and car.model == "nonlinear"
    assert car.parameters["ms"] == qcar.presets()[2]["parameters"]["ms"]
    assert car.replace(tyre="unilateral").tyre == "unilateral"
    assert pickle.loads(pickle.dumps(car)) == car
    assert repr(car) == "Vehicle(preset='car-nl', k1=25000.0)"


def test_roads_from_text_equal_the_classes():
    assert qcar.road("sine:amplitude=0.15,omega=30") == roads.Sine(amplitude=0.15, omega=30.0)
    assert (
        qcar.road("iso8608:class=C,seed=3").describe()
        == roads.Iso8608(road_class="C", seed=3).describe()
    )
    r = roads.Bump(height=0.1, shape="half-sine")
    assert pickle.loads(pickle.dumps(r)) == r
    p = roads.Profile([0.0, 1.0, 3.0], [0.0, 0.1, 0.0], speed=4.0)
    q = pickle.loads(pickle.dumps(p))
    assert q == p and q.describe() != ""


def test_stubs_name_every_function_of_the_native_module():
    import pathlib

    stub = (pathlib.Path(qcar.__file__).parent / "_qcar.pyi").read_text()
    for name in dir(_qcar):
        if not name.startswith("_"):
            assert f"def {name}(" in stub or f"class {name}" in stub, name
