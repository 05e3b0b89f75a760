# GitHub Classroom autograding for a student's copy of this course. Each push grades every
# exercise offscreen on lavapipe and reports per-check points to Classroom.
name: Autograding

on:
  push:
  workflow_dispatch:

permissions:
  checks: write
  actions: read
  contents: read

jobs:
  autograding:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            target
          key: kata-${{ runner.os }}-${{ hashFiles('Cargo.lock') }}
      - name: Install lavapipe
        run: sudo apt-get update && sudo apt-get install -y mesa-vulkan-drivers
      - name: Grade
        id: kata
        env:
          KATA_HIDDEN_SEED: ${{ secrets.KATA_HIDDEN_SEED }}
        run: bash .github/classroom/grade.sh
      - name: Report to Classroom
        uses: classroom-resources/autograding-grading-reporter@v1
        env:
          KATA_RESULTS: ${{ steps.kata.outputs.result }}
        with:
          runners: kata
