"""The one error a scene can raise: it names the file, the table, the key and the problem."""


class SceneError(ValueError):
    def __init__(self, where, problem):
        self.where, self.problem = where, problem
        super().__init__(f"{where}: {problem}")
