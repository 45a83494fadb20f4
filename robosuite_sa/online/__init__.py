"""The paper's online study as a web survey: settings, the robot's motion, the pages, the
answers' store, the export and report, and simulated respondents (docs/online.md)."""
