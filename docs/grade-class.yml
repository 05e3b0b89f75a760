# Grading a whole class in parallel on GitHub Actions: each matrix job grades one shard of the
# submissions, and a final job merges the shards' summaries. Copy it to .github/workflows/ of the
# instructor's repository (the course workspace, with the students' folders checked out under
# class/, e.g. by a step that clones each student repository).
name: grade-class
on: workflow_dispatch

jobs:
  grade:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            target
          key: kata-${{ runner.os }}-${{ hashFiles('Cargo.lock') }}
      - run: sudo apt-get update && sudo apt-get install -y mesa-vulkan-drivers
      # (fetch the submissions into class/ here)
      - name: Grade shard ${{ matrix.shard }} of 4
        env:
          KATA_HIDDEN_SEED: ${{ secrets.KATA_HIDDEN_SEED }}
        # Exit 1 only means some submission did not pass; 2 means the grader failed.
        run: |
          cargo run -q -p harness -- grade ex2 class/*/ex2 --shard ${{ matrix.shard }}/4 --summary out || [ $? -eq 1 ]
      - uses: actions/upload-artifact@v4
        with:
          name: summary-${{ matrix.shard }}
          path: out/

  merge:
    needs: grade
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with:
          path: shards
      - run: cargo run -q -p harness -- merge shards/*/summary.json --summary class-summary
      - uses: actions/upload-artifact@v4
        with:
          name: class-summary
          path: class-summary/
