# Where the coordinator writes its run (results.json, evaluations.csv, checkpoint.pb, the
# resolved config); it outlives the Job's pod, and a restarted pod resumes from its checkpoint.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: ramone-results
  namespace: ramone-tune
  labels:
    app.kubernetes.io/name: ramone-tune
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 1Gi
