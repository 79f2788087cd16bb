"""The re-score figure's axis labels: a group's name wrapped at its hyphens, nothing lost."""

import re

from hypothesis import given
from hypothesis import strategies as st

from evorobo_studies.modular.rescore.report import tick_label

WORD = st.text("abcz=0129_ .(),", min_size=1, max_size=40)


@given(st.lists(WORD, min_size=1, max_size=8), st.integers(5, 40))
def test_the_words_come_back_in_order_and_lines_keep_the_width(words, width):
    name = "-".join(words)
    label = tick_label(name, width)
    # the lines, joined again, are the name: every break is after a hyphen
    assert label.replace("-\n", "-") == name
    for line in label.split("\n"):
        # a line is longer than the width (plus its hyphen) only when it is one word
        assert len(line) <= width + 1 or "-" not in line.rstrip("-")


def test_override_prefixes_are_dropped_and_sources_split():
    name = "modular-plane-evolution.population=100-evolution.generations=100-task.robust=true"
    assert tick_label(name) == "modular-plane-population=100-\ngenerations=100-robust=true"
    assert tick_label("hand-built (robust, 800 ev.): plane-axle") == \
        "hand-built (robust, 800 ev.)\nplane-axle"
    assert not re.search(r"evolution\.|task\.", tick_label("a-task.x=1-evolution.y=2"))
