# GitHub Classroom autograding for a student's copy of this course. Each push grades every
# exercise offscreen on lavapipe and reports per-check points to Classroom.
#
# The student's repository is the student edition (`harness publish student`): it has no
# solutions/, so this workflow grades the public scenes only. Hidden variants are rendered from
# the solutions, and run only where they are: the Gradescope autograder (`harness publish
# gradescope`) or the instructor's batch grading (docs/grade-class.yml).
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
        run: bash .github/classroom/grade.sh
      - name: Report to Classroom
        uses: classroom-resources/autograding-grading-reporter@v1
        env:
          KATA_RESULTS: ${{ steps.kata.outputs.result }}
        with:
          runners: kata
