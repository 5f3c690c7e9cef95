"""The records: the one SQL database, its tables and migrations, the submissions, gradings, quiz answers and throttles stored in it, the data directory, retention and backups."""
