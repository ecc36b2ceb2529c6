import json

from gebt.cli import main


def test_evolve_json(ti_cpu, capsys, tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text("task: foraging\npreset: geese2019\nrecord_every: 10\nevolution: {agents: 12}\n"
                   "test: {runs: 3, steps: 20}\nge: {stall_steps: 5}\nsampling: {method: top, fraction: 0.25}\n")
    code = main(["evolve", str(cfg), "--steps", "30", "--seed", "3", "--arenas", "2", "--set", "world.size=[60,60]",
                 "--json"])
    out = capsys.readouterr().out
    assert code == 0
    doc = json.loads(out)
    assert set(doc) == {"history", "sampled", "test"}
    assert [r["step"] for r in doc["history"]] == [0, 10, 20, 30]
    for key in ("task_score", "mean_fitness", "best_fitness", "genetic_steps", "exchanges",
                "distinct_phenotypes", "mean_tree_size"):
        assert key in doc["history"][-1]
    assert len(doc["sampled"]) == 2 and all(len(s["trees"]) == 3 for s in doc["sampled"])
    assert doc["sampled"][0]["trees"][0]["type"] in ("sequence", "selector")
    ev, hc = doc["test"]["evolved"], doc["test"]["handcoded"]
    assert len(ev["runs"]) == 2 * 3 and len(hc["runs"]) == 3
    assert {r["arena"] for r in ev["runs"]} == {0, 1}
    for r in ev["runs"] + hc["runs"]:
        assert 0 <= r["final_score"] <= 100 and len(r["scores"]) == 2


def test_evolve_rejects_bad_options(capsys, tmp_path):
    assert main(["evolve", str(tmp_path / "missing.yaml")]) == 2
    assert "config file not found" in capsys.readouterr().err
    assert main(["evolve", "configs/foraging.yaml", "--set", "ge.childrn=3"]) == 2
    assert "ge.children" in capsys.readouterr().err
