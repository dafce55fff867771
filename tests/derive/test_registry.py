"""The derivation registry: ordered, every input derived before use, explainable."""
from derive.registry import CHAIN, derivation, lineage


def test_every_input_is_derived_before_it_is_used():
    seen = set()
    for label, inputs, rule, step in CHAIN:
        assert set(inputs) <= seen, label
        assert rule and callable(step)
        seen.add(label)
    assert len(seen) == len(CHAIN)


def test_lineage_of_dif_1_walks_back_to_the_vector_statics():
    labels = [step.label for step in lineage("dif_1")]
    assert labels[-1] == "dif_1"
    for needed in ("F", "dis", "kir1_a", "a", "ar", "f1r", "eq_A", "dif1r"):
        assert needed in labels
    assert "p1" not in labels


def test_each_step_records_the_function_named_by_its_label():
    for step in derivation().values():
        assert step.function.startswith("derive.")
