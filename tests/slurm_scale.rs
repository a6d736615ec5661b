//! `table slurm` at scale (issue 23, finding 7): on main 9e55760 100 000
//! shards of an 8-cell grid were accepted and the merge script carried
//! every store on one command line (5.6 MB; from about 40 000 shards `bash
//! merge.sbatch` failed with "Argument list too long", after the whole
//! array ran). Shards beyond the cells are refused; the merge reads its
//! stores from a list.

mod common;

use common::*;

#[test]
fn more_shards_than_cells_are_refused_and_the_merge_reads_a_list() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let config = table_test();
    let slurm = |n: &str| {
        let n = format!("--shards={n}");
        run_in(
            s,
            &[
                "table", "slurm", "--config", &config, "--out", "t.h5", &n, "--json",
            ],
        )
    };
    refused(
        &slurm("100000"),
        "100000 shards of 8 cells",
        &["--shards", "[1, 8]", "8 cells"],
    );
    assert!(snapshot(s).is_empty(), "a refused job wrote files");
    let v: serde_json::Value = serde_json::from_str(&ok(&slurm("2"), "2 shards")).unwrap();
    let merge = std::fs::read_to_string(v["merge_script"].as_str().unwrap()).unwrap();
    assert!(
        merge.len() < 2000 && merge.contains("--stores-from"),
        "{merge}"
    );
    // the list works as the merge job uses it
    for k in ["0/2", "1/2"] {
        let args = ["table", "--config", &config, "--out", "t.h5", "--shard", k];
        ok(&run_in(s, &args), "a shard");
    }
    let list = v["stores_list"].as_str().unwrap();
    ok(
        &run_in(
            s,
            &["table", "merge", "--out", "t.h5", "--stores-from", list],
        ),
        "merge --stores-from",
    );
    ok(
        &run_in(s, &["table", "status", "--stores-from", list]),
        "status --stores-from",
    );
    assert!(s.join("t.h5").exists());
}
