"""The exercises: read and checked from web/exercises/, kept secret when open, and their pages."""
