"""Classes and their people: students, sessions and CSRF, the instructor's sign-in, joining, per-class exercise settings, the gradebook, the Moodle CSV and the instructor's pages."""
