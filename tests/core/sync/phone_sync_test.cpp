// Placeholder filled in once the real-capture fixture exists.
