"""The ant's bit-string FSM genome (Tracker's encoding): decoding against a plain-Python
reference, the round trip machine -> bits -> machine, the four actions against a plain stepper,
and the genome kind through the loop (segments resume bit for bit; bad keys are one line)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from evorobo.errors import UserError
from evorobo.genomes.bits_space import pack_bits
from evorobo.tasks.ant import bits as B
from evorobo.tasks.ant.kernel import run_tables
from evorobo.tasks.ant.trails import load_trail
from evorobo.tasks.resolve import resolve_config, run_segment
from evorobo_studies.jefferson.analysis import _run


def test_genome_length_is_genesys_453_bits():
    assert B.genome_bits(32) == 453
    assert B.state_bits(32) == 5 and B.state_bits(5) == 3 and B.state_bits(1) == 1


def decode_reference(bits, states):
    """Fields read as strings of digits, most significant bit first."""
    b = B.state_bits(states)

    def field(row, pos, nb):
        return int("".join(str(int(x)) for x in row[pos:pos + nb]), 2)

    tables = np.zeros((len(bits), states, 2), np.int32)
    starts = np.zeros(len(bits), np.int64)
    for i, row in enumerate(bits):
        starts[i] = field(row, 0, b) % states
        pos = b
        for s in range(states):
            for inp in range(2):
                tables[i, s, inp] = ((field(row, pos, b) % states) << 3) | int(
                    B.ENCODE[field(row, pos + b, 2)])
                pos += b + 2
    return tables, starts


def encode_reference(action, nxt, start, states):
    b = B.state_bits(states)

    def bits_of(v, nb):
        return [int(c) for c in format(int(v), f"0{nb}b")]

    out = bits_of(start, b)
    for s in range(states):
        for inp in range(2):
            out += bits_of(nxt[s, inp], b) + bits_of(action[s, inp], 2)
    return np.array(out, np.uint8)


@settings(max_examples=40, deadline=None)
@given(states=hs.sampled_from([1, 2, 3, 5, 8, 13, 32, 100]), n=hs.integers(1, 300),
       seed=hs.integers(0, 2**32 - 1))
def test_decode_matches_the_reference(states, n, seed):
    rng = np.random.default_rng(seed)
    bits = rng.integers(0, 2, (n, B.genome_bits(states))).astype(np.uint8)
    tables, starts = B.decode(pack_bits(bits), states)  # n < 256: one thread, else parallel
    ref_t, ref_s = decode_reference(bits, states)
    assert np.array_equal(tables, ref_t) and np.array_equal(starts, ref_s)


@settings(max_examples=40, deadline=None)
@given(states=hs.integers(1, 40), seed=hs.integers(0, 2**32 - 1))
def test_machine_to_bits_and_back(states, seed):
    rng = np.random.default_rng(seed)
    action = rng.integers(0, 4, (states, 2))
    nxt = rng.integers(0, states, (states, 2))
    start = int(rng.integers(0, states))
    bits = encode_reference(action, nxt, start, states)
    assert len(bits) == B.genome_bits(states)
    a2, n2, s2 = B.unpack(bits, states)
    assert np.array_equal(a2, action) and np.array_equal(n2, nxt) and s2 == start
    text = "".join(map(str, bits.tolist()))
    a3, n3, s3 = B.from_text(text, states)
    assert np.array_equal(a3, action) and s3 == start
    assert np.array_equal(B.pack(action, nxt), B.decode(pack_bits(bits[None]), states)[0][0])


def test_four_action_machines_match_a_plain_stepper():
    rng = np.random.default_rng(7)
    trail = load_trail("johnmuir")
    for states in (1, 2, 7, 32):
        n = 40
        action = rng.integers(0, 4, (n, states, 2))
        nxt = rng.integers(0, states, (n, states, 2))
        starts = rng.integers(0, states, n)
        food, used = run_tables(B.pack(action, nxt), trail, 200, starts)
        for i in range(n):
            eaten, steps, _, _ = _run(action[i], nxt[i], int(starts[i]), trail, 200)
            assert (food[i], used[i]) == (eaten, steps if eaten >= trail.food else 200)


def _config(**evolution):
    return resolve_config({
        "experiment": {"name": "bits", "seed": 3},
        "task": {"kind": "ant", "trail": "johnmuir", "steps": 200},
        "genome": {"kind": "bits", "states": 8},
        "evolution": {"population": 200, "generations": 6, "selection": "tournament",
                      "tournament_size": 3, "crossover": 1.0, "mutation": 0.0, "elitism": 1,
                      "stop_at_success": False, **evolution}})


@pytest.mark.parametrize("selection", ["tournament", "roulette"])
def test_genome_kind_runs_in_the_loop_and_resumes_bit_for_bit(selection):
    cfg = _config(selection=selection)
    whole = run_segment(cfg, 0, None, 6)
    first = run_segment(cfg, 0, None, 2)
    rest = run_segment(cfg, 0, first["checkpoint"], 6)
    recs = first["generations"] + rest["generations"]
    assert recs == whole["generations"]
    assert rest["final"] == whole["final"]
    best = [r["best"] for r in recs]
    assert best == sorted(best) and best[-1] > best[0]  # one elite: never worse
    assert whole["final"]["best_text"].startswith("start ")
    assert len(whole["final"]["best_genome"]) == B.genome_bits(8)


def test_replay_of_a_stored_genome_eats_what_the_kernel_says():
    from evorobo.tasks.ant import task

    cfg = _config()
    res = run_segment(cfg, 0, None, 6)
    genome = res["final"]["best_genome"]
    tc = task.TaskConfig(trail="johnmuir", steps=200)
    rep = task.replay(tc, cfg["genome"], genome, 0)
    assert rep["eaten"][-1] == res["final"]["best_fitness"]


@pytest.mark.parametrize("genome,msg", [({"states": 0}, "genome.states"),
                                        ({"states": 70000}, "genome.states"),
                                        ({"bit_rate": 1.5}, "genome.bit_rate"),
                                        ({"length": 9}, "genome.length")])
def test_bad_genome_keys_are_one_line(genome, msg):
    with pytest.raises(UserError, match=msg) as exc:
        resolve_config({"experiment": {"name": "x"}, "task": {"kind": "ant"},
                        "genome": {"kind": "bits", **genome}})
    assert "\n" not in str(exc.value)


def test_the_former_gas_perfect_ant_decodes_to_its_machine_and_is_perfect():
    """The perfect ant of the study's first run (docs/figures/memory/jefferson-summary.json, made
    by the GA before it ran in the engine): the same encoding reads the same machine."""
    import json
    from pathlib import Path

    doc = Path(__file__).resolve().parents[3] / "docs" / "figures" / "memory" / \
        "jefferson-summary.json"
    fp = json.loads(doc.read_text())["first_perfect"]
    action, nxt, start = B.from_text(fp["genome"], 32)
    m = fp["machine"]
    assert start == m["start"] and nxt.tolist() == m["next"]
    assert [[B.ACTIONS[a] for a in row] for row in action.tolist()] == m["action"]
    tables, starts = B.decode(pack_bits((np.frombuffer(fp["genome"].encode(), np.uint8)
                                         - ord("0"))[None]), 32)
    food, used = run_tables(tables, load_trail("johnmuir"), 200, starts)
    assert (int(food[0]), int(used[0])) == (89, fp["steps_used"])
