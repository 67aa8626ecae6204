"""A session's configuration describes itself from its own fields, so none is left out
of summary.json's source, the recording's properties or the manifest."""

from dataclasses import fields

from hri_sim.participants.hazard import MODELS
from hri_sim.participants.markov import HumanTraits
from hri_sim.session import SessionConfig


def test_describe_names_every_field_of_the_configuration():
    described = SessionConfig().describe()
    reactive = SessionConfig(participant="reactive").describe()
    for f in fields(SessionConfig):
        if f.name == "human":
            assert {f"human_{t.name}" for t in fields(HumanTraits)} <= set(described)
        elif f.name == "participant_parameters":      # each parameter by name
            assert {f"human_{name}" for name in MODELS["reactive"].parameters} <= set(reactive)
        elif f.name == "participant":       # a study's "participant" is its id
            assert described["participant_model"] == "markov"
        else:
            assert f.name in described, f.name


def test_describe_gives_plain_values_and_none_for_what_did_not_act():
    described = SessionConfig(kinematic=True).describe()
    assert described["perception_size"] is None           # acts only with the camera
    assert described["scene"] is None and described["physics_hz"] is None   # kinematic
    assert described["deadline_s"] is None
    camera = SessionConfig(perception="camera", perception_size=(256, 192)).describe()
    assert camera["perception_size"] == "256x192"
    assert camera["human_look_away_rate"] == 0.2 and camera["human_p_initially_looking"] == 0.5
