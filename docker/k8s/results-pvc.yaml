# The coordinator's results directory survives its pod: a retried pod resumes from the
# checkpoint on it, and the results stay after the Job ends (read them with a pod that mounts the
# claim, or `kubectl cp` from a running one). One writer: ReadWriteOnce.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: dptune-results
  labels: {app: dptune}
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 1Gi}
