"""The quizzes: read and checked from web/quizzes/, on their lesson's page and their own."""
